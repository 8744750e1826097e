// The link to `seabed serve` (docs/protocol.md): HTTP requests carrying the
// page's ?token=, the WebSocket announced by /api/info, requests matched to
// their ack or error by id, and reconnection with exponential backoff when the
// server goes away (each attempt fetches /api/info again, since a restarted
// server may have a new WebSocket port).

const token = new URLSearchParams(location.search).get('token');

// The URL with the page's token added as a query parameter (fetches, the
// WebSocket, and the URDF and meshes that three.js loads).
export function withToken(url) {
  if (!token) return url;
  const u = new URL(url, location.href);
  u.searchParams.set('token', token);
  return /^[a-z]+:/i.test(url) ? u.href : u.pathname + u.search + u.hash;
}

export async function fetchJson(path, options = {}) {
  const response = await fetch(withToken(path), options);
  let body = null;
  try {
    body = await response.json();
  } catch (e) {
    throw new Error(`${path}: HTTP ${response.status}, not JSON`);
  }
  if (!response.ok) throw new Error(`${path}: HTTP ${response.status}: ${body && body.error}`);
  return body;
}

// The server announces the address it bound; when that is a wildcard address
// the browser reaches it by the host it loaded the page from.
function websocketUrl(info) {
  const u = new URL(info.websocket_url);
  if (u.hostname === '0.0.0.0' || u.hostname === '[::]' || u.hostname === '::') {
    u.hostname = location.hostname;
  }
  return withToken(u.href);
}

const kBackoffStartMs = 250;
const kBackoffMaxMs = 5000;
const kRequestTimeoutMs = 10000;

export class Connection {
  // handlers: {message(msg), status(state, detail), info(info)}; state is
  // "connecting" | "connected" | "reconnecting".
  constructor(handlers) {
    this.handlers = handlers;
    this.ws = null;
    this.info = null;
    this.nextId = 1;
    this.pending = new Map();
    this.backoffMs = kBackoffStartMs;
    this.everConnected = false;
  }

  start() {
    this.attempt();
  }

  async attempt() {
    this.handlers.status(this.everConnected ? 'reconnecting' : 'connecting');
    let info;
    try {
      info = await fetchJson('/api/info');
    } catch (e) {
      this.retry(`server unreachable (${e.message})`);
      return;
    }
    this.info = info;
    this.handlers.info(info);
    const ws = new WebSocket(websocketUrl(info));
    this.ws = ws;
    ws.onopen = () => {
      this.backoffMs = kBackoffStartMs;
      this.everConnected = true;
      this.handlers.status('connected');
    };
    ws.onmessage = (event) => this.receive(event.data);
    ws.onclose = (event) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.failPending('connection closed');
      this.retry(`WebSocket closed (${event.code}${event.reason ? ': ' + event.reason : ''})`);
    };
  }

  retry(detail) {
    this.handlers.status(this.everConnected ? 'reconnecting' : 'connecting', detail);
    const delay = this.backoffMs;
    this.backoffMs = Math.min(this.backoffMs * 2, kBackoffMaxMs);
    setTimeout(() => this.attempt(), delay);
  }

  receive(text) {
    let msg;
    try {
      msg = JSON.parse(text);
    } catch (e) {
      console.warn('seabed: a WebSocket frame that is not JSON', text.slice(0, 200));
      return;
    }
    if ((msg.type === 'ack' || msg.type === 'error') && msg.id != null && this.pending.has(msg.id)) {
      const { resolve, reject, timer } = this.pending.get(msg.id);
      clearTimeout(timer);
      this.pending.delete(msg.id);
      msg.answered = true;
      if (msg.type === 'ack') resolve(msg);
      else reject(new Error(msg.message));
    }
    this.handlers.message(msg);
  }

  failPending(why) {
    for (const { reject, timer } of this.pending.values()) {
      clearTimeout(timer);
      reject(new Error(why));
    }
    this.pending.clear();
  }

  get connected() {
    return this.ws !== null && this.ws.readyState === WebSocket.OPEN;
  }

  // Sends a message and resolves with its ack, or rejects with the server's
  // error text (or a timeout / closed connection).
  request(msg) {
    if (!this.connected) return Promise.reject(new Error('not connected to the server'));
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error(`no answer from the server within ${kRequestTimeoutMs / 1000} s`));
      }, kRequestTimeoutMs);
      this.pending.set(id, { resolve, reject, timer });
      this.ws.send(JSON.stringify({ ...msg, id }));
    });
  }

  set(path, value) {
    return this.request({ type: 'set', path, value });
  }

  command(name, args = {}) {
    return this.request({ type: 'command', name, ...args });
  }

  // Fire-and-forget (the repeated push commands): their acks only count.
  send(msg) {
    if (!this.connected) return;
    this.ws.send(JSON.stringify({ ...msg, id: this.nextId++ }));
  }
}
