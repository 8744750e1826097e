// End-to-end test of the browser viewer: the real `seabed serve` and a real
// headless Chromium (Debian's, driven by playwright-core, WebGL through
// SwiftShader). Checks, each with its own time limit (docs/viewer.md lists
// them): the arm is drawn; the scenario picker loads table_contact and the
// contact-mode badge turns on; the threshold slider reaches GET /api/params
// and the hysteresis follows; dragging a link pushes the arm off its
// unpushed path; compare mode with the controllers' figures; the pause
// toggle, step; recording with its indicator; two pages stay in step; a
// refused value snaps back; a 2 N threshold counts false entries; the safety
// panel, detection delay, the supervisor badge and the latched alarm in
// hand_clamp; a page opened after the run ended starts it again; the layout
// at 800x600 and 1280x720; --token;
// replay of a seabed run (file and --replay) with its verdicts; no file
// system path in any page's text; reconnection after a server restart.
// A console error or an uncaught exception on a page fails the test.
//
// node viewer_test.mjs --seabed PATH --source-root DIR --artifacts DIR
// Exit 0: passed, 1: failed, 77: skipped (no Chromium; with CI set a missing
// Chromium fails instead: CI must not lose the test unseen).
// Waits are for conditions (a frame drawn, an ack, the simulated time), never
// fixed sleeps; each check's time limit is multiplied by SEABED_TEST_TIME_SCALE
// (the sanitizer build sets it: its server is several times slower).

import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';

const kSkip = 77;
const kTimeScale = Math.max(1, Number(process.env.SEABED_TEST_TIME_SCALE) || 1);
const kTotalTimeout_ms = 600000 * kTimeScale;
const kCi = !!process.env.CI && !/^(0|false|no)$/i.test(process.env.CI);

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  if (i >= 0 && i + 1 < process.argv.length) return process.argv[i + 1];
  if (fallback !== undefined) return fallback;
  console.error(`viewer_test: missing --${name}`);
  process.exit(2);
}

const seabed = argument('seabed');
const sourceRoot = argument('source-root');
const artifacts = argument('artifacts');
const chromiumPath = process.env.SEABED_CHROMIUM || '/usr/bin/chromium';

if (!fs.existsSync(chromiumPath)) {
  const why = `no Chromium at ${chromiumPath} (scripts/bootstrap.sh installs Debian's chromium; ` +
    'SEABED_CHROMIUM chooses another)';
  if (kCi) {
    console.log(`FAIL: ${why}; with CI set the viewer test may not be skipped`);
    process.exit(1);
  }
  console.log(`SKIP: ${why}`);
  process.exit(kSkip);
}
let chromium;
try {
  ({ chromium } = createRequire(path.join(sourceRoot, 'web', 'package.json'))('playwright-core'));
} catch (e) {
  console.error(`FAIL: playwright-core not found in ${sourceRoot}/web/node_modules: run scripts/bootstrap.sh (${e.message})`);
  process.exit(1);
}
fs.mkdirSync(artifacts, { recursive: true });

// --- the server ---

function portIsFree(port) {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.once('error', () => resolve(false));
    s.listen(port, '127.0.0.1', () => s.close(() => resolve(true)));
  });
}

// Two free neighbouring ports: HTTP and the WebSocket.
async function freePorts() {
  for (let attempt = 0; attempt < 50; ++attempt) {
    const port = await new Promise((resolve) => {
      const s = net.createServer();
      s.listen(0, '127.0.0.1', () => {
        const p = s.address().port;
        s.close(() => resolve(p));
      });
    });
    if (port < 65535 && await portIsFree(port + 1)) return [port, port + 1];
  }
  throw new Error('found no two free neighbouring ports');
}

let server = null; // the main server; others come and go in `servers`
const servers = new Set();
const serverLog = [];

function stopServers() {
  for (const s of servers) if (s.exitCode === null && s.signalCode === null) s.kill('SIGKILL');
}
process.on('exit', stopServers);
for (const signal of ['SIGINT', 'SIGTERM']) {
  process.on(signal, () => {
    stopServers();
    process.exit(1);
  });
}

// Starts `seabed serve SCENARIO` on the given or two free ports, with extra
// arguments; resolves when /healthz answers. Its output goes to LOGNAME.
async function startServer(scenario, { ports = null, extra = [], logName = 'server.log', append = false } = {}) {
  const [httpPort, wsPort] = ports || await freePorts();
  const args = ['serve', ...(scenario ? [scenario] : []), '--port', String(httpPort), '--ws-port', String(wsPort), ...extra];
  const child = spawn(seabed, args, { cwd: sourceRoot, stdio: ['ignore', 'pipe', 'pipe'] });
  servers.add(child);
  child.on('exit', () => servers.delete(child));
  const logFile = fs.createWriteStream(path.join(artifacts, logName), { flags: append ? 'a' : 'w' });
  for (const stream of [child.stdout, child.stderr]) {
    stream.on('data', (d) => {
      logFile.write(d);
      serverLog.push(...d.toString().split('\n').filter(Boolean));
      if (serverLog.length > 40) serverLog.splice(0, serverLog.length - 40);
    });
  }
  const base = `http://127.0.0.1:${httpPort}`;
  child.ports = [httpPort, wsPort];
  child.base = base;
  const token = extra.includes('--token') ? `?token=${extra[extra.indexOf('--token') + 1]}` : '';
  const deadline = Date.now() + 15000 * kTimeScale;
  while (Date.now() < deadline) {
    if (child.exitCode !== null) throw new Error(`seabed ${args.join(' ')} exited with ${child.exitCode}`);
    try {
      const r = await fetch(`${base}/healthz${token}`);
      if (r.ok) return child;
    } catch (e) {
      // not listening yet
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`seabed ${args.join(' ')}: no answer on ${base}/healthz within ${15 * kTimeScale} s`);
}

// --- helpers ---

// Time limits are for an unloaded machine and the release build; both helpers
// stretch them by kTimeScale.
async function withTimeout(ms, what, promise) {
  ms *= kTimeScale;
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms / 1000} s: ${what}`)), ms);
  });
  try {
    return await Promise.race([promise, timeout]);
  } finally {
    clearTimeout(timer);
  }
}

// Polls fn until it returns a truthy value; throws `what` on timeout.
async function until(ms, what, fn, interval = 100) {
  ms *= kTimeScale;
  const deadline = Date.now() + ms;
  let last;
  while (Date.now() < deadline) {
    last = await fn();
    if (last) return last;
    await new Promise((r) => setTimeout(r, interval));
  }
  throw new Error(`${what} (waited ${ms / 1000} s)`);
}

// Waits until the page has drawn `n` more frames of its render loop. The
// view draws when something changed: each poll asks for a new frame.
async function framesDrawn(page, n = 2) {
  const start = await page.evaluate(() => window.seabedViewer.scene.frameCount);
  await until(5000, `the page drew no ${n} new frames`, () => page.evaluate((k) => {
    window.seabedViewer.scene.invalidate();
    return window.seabedViewer.scene.frameCount >= k;
  }, start + n), 20);
}

// The state frame the server publishes after a no-op command (a pause while
// paused): what the simulation stands at once the server has looked again.
async function stateAfterARoundTrip(page) {
  await page.evaluate(() => { window.seabedViewer.stateBefore = window.seabedViewer.state; });
  await page.evaluate(() => window.seabedViewer.connection.command('pause'));
  return until(5000, 'no state frame after a pause while paused', () => page.evaluate(() =>
    (window.seabedViewer.state !== window.seabedViewer.stateBefore ? window.seabedViewer.state : null)), 20);
}

const consoleErrors = [];
// While the server is down on purpose, the browser logs its failed
// connection attempts as console errors: those only are expected then.
let serverDownOnPurpose = false;
const kConnectionRefused = /ERR_CONNECTION_REFUSED|WebSocket connection to .* failed|Failed to fetch/;

// Every page, for the final check that no page text shows a file path.
const pages = new Set();
const closedTexts = [];

// Opens the viewer and waits until it drew the arm and (live) got a state
// frame. The view draws on changes only: a paused run draws once.
async function openViewer(browser, url, name, viewport = { width: 1400, height: 850 }, { live = true } = {}) {
  const page = await browser.newPage({ viewport });
  page.name = name;
  pages.add(page);
  page.on('close', () => pages.delete(page));
  // What the page showed, kept for the path check when it closes.
  const close = page.close.bind(page);
  page.close = async (...args) => {
    try {
      closedTexts.push({ name, text: await pageTexts(page) });
    } catch (e) {
      // a page that cannot answer any more has nothing to check
    }
    return close(...args);
  };
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    if (serverDownOnPurpose && kConnectionRefused.test(m.text())) return;
    consoleErrors.push(`${name}: console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => consoleErrors.push(`${name}: uncaught: ${e.message}`));
  // Every error text the server sends this page, for the path check.
  await page.addInitScript(() => {
    window.seabedServerErrors = [];
    window.seabedEarliestT = Infinity; // the earliest simulated time of any state frame
    window.seabedWsLog = []; // the first messages and closes, for failure messages
    const t0 = performance.now();
    const note = (what) => {
      if (window.seabedWsLog.length < 12) window.seabedWsLog.push(`${((performance.now() - t0) / 1000).toFixed(2)} s ${what}`);
    };
    const Native = window.WebSocket;
    window.WebSocket = class extends Native {
      constructor(...args) {
        super(...args);
        note('open');
        this.addEventListener('close', (e) => note(`close ${e.code}`));
        this.addEventListener('message', (e) => {
          if (typeof e.data !== 'string') return;
          const type = /"type":"(\w+)"/.exec(e.data);
          const t = /"t":([0-9.eE+-]+)/.exec(e.data);
          const name = /"name":"(\w+)"/.exec(e.data);
          note(`${type ? type[1] : '?'}${type && type[1] === 'event' && name ? ' ' + name[1] : ''}${t ? ' t = ' + t[1] : ''}`);
          if (e.data.includes('"error"')) window.seabedServerErrors.push(e.data);
          const m = /"type":"state"/.test(e.data) && /"t":([0-9.eE+-]+)/.exec(e.data);
          if (m) window.seabedEarliestT = Math.min(window.seabedEarliestT, Number(m[1]));
        });
      }
    };
  });
  // The page's own scripts, not the rest of its resources: readiness is
  // checked below. The default 30 s is for an unloaded machine.
  await page.goto(url, { waitUntil: 'domcontentloaded', timeout: 30000 * kTimeScale });
  try {
    await until(40000, `${name}: the viewer did not load the arm${live ? ' and receive a state frame' : ''}`,
      () => page.evaluate((needState) => !!(window.seabedViewer && window.seabedViewer.ready &&
        (!needState || window.seabedViewer.state) && window.seabedViewer.scene.frameCount >= 1), live));
  } catch (e) {
    await page.close();
    throw e;
  }
  return page;
}

// Pixel statistics of a PNG, decoded by the browser itself.
function pngStats(page, png, other) {
  return page.evaluate(async ([a, b]) => {
    async function pixels(b64) {
      const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
      const bitmap = await createImageBitmap(blob);
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = canvas.getContext('2d');
      ctx.drawImage(bitmap, 0, 0);
      return ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
    }
    const p = await pixels(a);
    let sum = 0;
    let sum2 = 0;
    for (let i = 0; i < p.length; i += 4) {
      const lum = 0.299 * p[i] + 0.587 * p[i + 1] + 0.114 * p[i + 2];
      sum += lum;
      sum2 += lum * lum;
    }
    const n = p.length / 4;
    const result = { stddev: Math.sqrt(Math.max(0, sum2 / n - (sum / n) ** 2)), differing: 0 };
    if (b) {
      const q = await pixels(b);
      for (let i = 0; i < p.length && i < q.length; i += 4) {
        const d = Math.abs(p[i] - q[i]) + Math.abs(p[i + 1] - q[i + 1]) + Math.abs(p[i + 2] - q[i + 2]);
        if (d > 30) result.differing++;
      }
    }
    return result;
  }, [png.toString('base64'), other ? other.toString('base64') : null]);
}

async function getParams(base) {
  const r = await fetch(`${base}/api/params`);
  if (!r.ok) throw new Error(`GET /api/params: HTTP ${r.status}`);
  return (await r.json()).params;
}

async function postParams(base, body) {
  const r = await fetch(`${base}/api/params`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  });
  if (!r.ok) throw new Error(`POST /api/params ${JSON.stringify(body)}: HTTP ${r.status} ${await r.text()}`);
  return r.json();
}

// A step of many periods goes as steps of at most 250 (the same periods in
// the same order): the server gives a request 10 s to apply, which a long
// step may not get in the sanitizer build on a loaded machine.
const kStepChunk = 250;

async function postCommand(base, name, body = {}) {
  if (name === 'step' && Number.isInteger(body.periods) && body.periods > kStepChunk) {
    let ack = null;
    for (let left = body.periods; left > 0; left -= kStepChunk)
      ack = await postOneCommand(base, name, { ...body, periods: Math.min(kStepChunk, left) });
    return ack;
  }
  return postOneCommand(base, name, body);
}

async function postOneCommand(base, name, body) {
  const r = await fetch(`${base}/api/commands/${name}`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  });
  if (!r.ok) throw new Error(`POST /api/commands/${name}: HTTP ${r.status} ${await r.text()}`);
  return r.json();
}

async function getState(base) {
  const r = await fetch(`${base}/api/state`);
  if (!r.ok) throw new Error(`GET /api/state: HTTP ${r.status}`);
  return r.json();
}

// What of a text looks like a file system path: the source tree or the
// artefacts folder, an absolute path, or folders before a file name.
function pathsIn(text) {
  const found = [];
  for (const root of [sourceRoot, path.resolve(artifacts), process.env.HOME || '/root']) {
    if (root.length > 1 && text.includes(root)) found.push(root);
  }
  const re = /(?:^|[\s"'(=:])((?:\/|\.{1,2}\/|[\w.-]+\/)(?:[\w.-]+\/)*[\w.-]+\.(?:json|csv|urdf|obj|html|xml|txt|mjs|js|cc|h))\b/g;
  for (const m of text.matchAll(re)) {
    // The page's own URL routes are not file system paths.
    if (/^\/(?:api|viewer|vendor|robots)\//.test(m[1])) continue;
    found.push(m[1]);
  }
  return found;
}

// The text a person sees on a page, its tooltips and the server's error
// texts it received.
async function pageTexts(page) {
  return page.evaluate(() => {
    const titles = [...document.querySelectorAll('[title]')].map((e) => e.title);
    return [document.body.innerText, ...titles, ...(window.seabedServerErrors || [])].join('\n');
  });
}

// Whether every control of the page can be reached: each control scrolled
// into view inside its own scrolling container, then inside the window and
// on top at its centre, without the page itself having scrolled. The
// controls outside the panel are checked with the panel as the page opened
// (closed where it would cover the view), those inside it with the panel
// opened and its folders unfolded.
async function unreachableControls(page) {
  return page.evaluate(async () => {
    const frame = () => new Promise((r) => requestAnimationFrame(() => r()));
    const settle = async () => {
      await frame();
      await frame();
      // lil-gui opens its folders with a transition of their height.
      for (let i = 0; i < 100 && document.querySelector('.lil-transition'); ++i) {
        await new Promise((r) => setTimeout(r, 50));
      }
      await frame();
    };
    const bad = [];
    let count = 0;
    const checkAll = (selector) => {
      for (const e of document.querySelectorAll(selector)) {
        if (e.closest('.hidden')) continue;
        count++;
        const target = e.type === 'file' ? e.closest('label') : e;
        target.scrollIntoView({ block: 'nearest', inline: 'nearest' });
        const scrolled = window.scrollX !== 0 || window.scrollY !== 0 ||
          document.documentElement.scrollTop !== 0 || document.body.scrollTop !== 0;
        const r = target.getBoundingClientRect();
        const x = r.left + Math.min(r.width / 2, 8);
        const y = r.top + r.height / 2;
        const inside = r.width > 0 && r.height > 0 && x >= 0 && y >= 0 && x < innerWidth && y < innerHeight;
        const hit = inside ? document.elementFromPoint(x, y) : null;
        const controller = target.closest('.lil-controller');
        const onTop = hit && (hit === target || target.contains(hit) || hit.contains(target) ||
          (controller && controller.contains(hit)));
        if (scrolled || !inside || !onTop) {
          const name = controller && controller.querySelector('.lil-name')
            ? controller.querySelector('.lil-name').textContent : (e.id || e.textContent || e.className);
          bad.push(`${name.trim()}${scrolled ? ' (the page scrolled)' : !inside ? ' (outside the window)' : ` (covered by ${hit && (hit.id || hit.className)})`}`);
          window.scrollTo(0, 0);
          document.documentElement.scrollTop = 0;
          document.body.scrollTop = 0;
        }
      }
    };
    for (const b of document.querySelectorAll('.plot-box.folded .fold')) b.click();
    await settle();
    checkAll('header button, #camera-buttons button, #threshold-row input, #force-scale, .plot-head button, ' +
      '#replay-bar input, #replay-bar button, #legend3d summary');
    if (document.body.classList.contains('panel-closed')) document.getElementById('panel-toggle').click();
    for (const t of document.querySelectorAll('.lil-gui .lil-title')) {
      if (t.parentElement.classList.contains('lil-closed')) t.click();
    }
    await settle();
    checkAll('#panel .lil-controller input, #panel .lil-controller select, #panel .lil-controller button');
    const pageSize = {
      scrollWidth: document.documentElement.scrollWidth, scrollHeight: document.documentElement.scrollHeight,
    };
    return { bad, page: pageSize, count };
  });
}

// Clicks a lil-gui slider at a fraction of its width; returns the value the
// viewer then shows for that parameter (after the server's ack).
async function clickSlider(page, paramPath, fraction) {
  await page.bringToFront();
  const before = await page.evaluate((p) => window.seabedViewer.controls.value(p), paramPath);
  const slider = page.locator(`[data-path="${paramPath}"] .lil-slider`);
  const box = await slider.boundingBox();
  if (!box) throw new Error(`no lil-gui slider for ${paramPath}`);
  await page.mouse.click(box.x + fraction * box.width, box.y + box.height / 2);
  return until(5000, `${paramPath}: the slider did not move from ${before}, or the viewer got no ack for it`,
    () => page.evaluate(([p, old]) => {
      const c = window.seabedViewer.controls.params.get(p);
      const shown = window.seabedViewer.controls.value(p);
      return c && !c.pending && shown !== old ? { before: old, shown, confirmed: c.confirmed } : null;
    }, [paramPath, before]));
}

// Frames {t, q} of the page's live stream while fn runs, from a reset on.
async function recordRun(page, until_s, during) {
  await page.evaluate(() => {
    const v = window.seabedViewer;
    v.recorded = [];
    v.recording = true;
    const c = v.connection;
    if (!c.recordHook) {
      c.recordHook = true;
      const handler = c.handlers.message;
      c.handlers.message = (msg) => {
        if (msg.type === 'state' && v.recording) v.recorded.push({ t: msg.t, q: msg.q, push: msg.push });
        handler(msg);
      };
    }
  });
  await page.evaluate(() => window.seabedViewer.connection.command('reset'));
  // Frames after the reset: time restarts near zero.
  await until(5000, 'no state after the reset started again near t = 0',
    () => page.evaluate(() => {
      const r = window.seabedViewer.recorded;
      const k = r.findIndex((f, i) => i > 0 ? f.t < r[i - 1].t : f.t < 0.2);
      if (k < 0) return false;
      window.seabedViewer.recorded = r.slice(k);
      return true;
    }));
  if (during) await during();
  await until(30000, `the run did not reach t = ${until_s} s`,
    () => page.evaluate((tEnd) => {
      const r = window.seabedViewer.recorded;
      return r.length && r[r.length - 1].t >= tEnd;
    }, until_s));
  return page.evaluate(() => {
    window.seabedViewer.recording = false;
    return window.seabedViewer.recorded;
  });
}

// The largest joint difference between a run and a reference run at the
// run's frame times (the reference interpolated linearly between its frames;
// the two runs stream frames at different control periods).
function maxDeviation(reference, run, tFrom, tTo) {
  let worst = 0;
  let j = 0;
  for (const f of run) {
    if (f.t < tFrom || f.t > tTo) continue;
    while (j + 1 < reference.length && reference[j + 1].t <= f.t) j++;
    const a = reference[j];
    const b = reference[j + 1];
    if (!b || a.t > f.t || b.t - a.t > 0.1 || b.t === a.t) continue;
    const w = (f.t - a.t) / (b.t - a.t);
    for (let i = 0; i < f.q.length; ++i) {
      worst = Math.max(worst, Math.abs(f.q[i] - (a.q[i] + w * (b.q[i] - a.q[i]))));
    }
  }
  return worst;
}

// --- the checks ---

const results = [];

async function check(name, ms, fn) {
  const t0 = Date.now();
  try {
    const detail = await withTimeout(ms, name, fn());
    results.push({ name, ok: true });
    console.log(`ok - ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)${detail ? ': ' + detail : ''}`);
  } catch (e) {
    results.push({ name, ok: false });
    console.log(`FAIL - ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s): ${e.message}`);
  }
}

async function main() {
  const t0 = Date.now();
  server = await startServer('assets/scenarios/pick.json');
  const base = server.base;
  console.log(`seabed serve at ${base}`);
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--no-first-run', '--disable-default-apps', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  let page = null;
  try {
    await check('the page draws the arm', 45000, async () => {
      page = await openViewer(browser, `${base}/`, 'page 1');
      const canvas = page.locator('#canvas-host canvas');
      const withArm = await canvas.screenshot();
      await page.screenshot({ path: path.join(artifacts, 'viewer.png') });
      await page.evaluate(() => { window.seabedViewer.scene.robot.visible = false; });
      await framesDrawn(page, 3);
      const withoutArm = await canvas.screenshot();
      await page.evaluate(() => { window.seabedViewer.scene.robot.visible = true; });
      const stats = await pngStats(page, withArm, withoutArm);
      // A blank canvas has a luminance deviation of 0; the scene's grid and
      // objects alone give a few grey levels. The arm covers thousands of
      // pixels at this viewport; 500 leaves room for any pose.
      if (stats.stddev < 3) throw new Error(`the canvas looks blank (luminance std dev ${stats.stddev.toFixed(2)})`);
      if (stats.differing < 500) throw new Error(`hiding the arm changed only ${stats.differing} pixels: the arm is not drawn`);
      return `luminance std dev ${stats.stddev.toFixed(1)}, ${stats.differing} pixels are the arm; screenshot ${path.join(artifacts, 'viewer.png')}`;
    });
    if (!page) throw new Error('the page did not load: the other checks need it');

    await check('table_contact from the scenario picker enters contact mode', 45000, async () => {
      const select = page.locator('[data-path="scenario"] select');
      const options = await select.locator('option').allTextContents();
      const label = options.find((o) => /^table_contact\b/.test(o));
      if (!label) throw new Error(`the scenario picker has no table_contact (options: ${options.join(', ')})`);
      await select.selectOption({ label });
      await until(10000, 'no hello for table_contact after picking it',
        () => page.evaluate(() => window.seabedViewer.hello.scenario.name === 'table_contact'));
      await postParams(base, { 'server.time_scale': 3 });
      await until(5000, 'the time-scale control did not follow the params broadcast to 3',
        () => page.evaluate(() => window.seabedViewer.controls.value('server.time_scale') === 3));
      const seen = await until(30000, 'the #contact-mode badge did not turn on', () => page.evaluate(() => {
        const badge = document.getElementById('contact-mode');
        return badge.className.split(' ').includes('on')
          ? { text: badge.textContent, t: window.seabedViewer.state.t } : null;
      }), 20);
      await page.screenshot({ path: path.join(artifacts, 'contact_mode.png') });
      return `badge "${seen.text}" at t = ${seen.t.toFixed(2)} s`;
    });

    await check('the threshold slider sets control.contact_threshold_N and the hysteresis follows', 15000, async () => {
      const p = 'control.contact_threshold_N';
      const h = 'control.contact_hysteresis_N';
      const before = await getParams(base);
      const { shown, confirmed } = await clickSlider(page, p, 0.7);
      if (shown !== confirmed) throw new Error(`the slider shows ${shown}, the server confirmed ${confirmed}`);
      const after = await until(5000, `GET /api/params did not report ${shown}`,
        async () => { const v = await getParams(base); return v[p] === shown ? v : null; });
      // "hysteresis follows threshold" (on by default) keeps the release
      // level's share: the new hysteresis is the old share of the new
      // threshold (the viewer rounds it to 1 mN).
      const want = Math.round(shown * (before[h] / before[p]) * 1000) / 1000;
      if (Math.abs(after[h] - want) > 1e-9) {
        throw new Error(`the hysteresis is ${after[h]} N, not ${want} N (${before[h]} / ${before[p]} of ${shown} N)`);
      }
      const release = await until(5000, 'the threshold row does not show the new release level', () => page.evaluate((r) =>
        (document.getElementById('release-value').textContent.includes(r.toFixed(2)) ? document.getElementById('release-value').textContent : null),
      shown - want));
      await postParams(base, { [p]: before[p], [h]: before[h] });
      return `${before[p]} N -> ${after[p]} N, hysteresis ${before[h]} N -> ${after[h]} N ("${release}")`;
    });

    await check('dragging a link pushes the arm off its unpushed path', 90000, async () => {
      const tEnd = 3.0;
      const reference = await recordRun(page, tEnd);
      const repeat = await recordRun(page, tEnd);
      let pushes = 0;
      let tGrab = null;
      const pushed = await recordRun(page, tEnd, async () => {
        await until(5000, 'the run did not reach t = 0.3 s', () =>
          page.evaluate(() => window.seabedViewer.state.t >= 0.3));
        // Grabbed while paused: the thin link does not slip away between
        // finding it on the screen and pressing the button.
        const paused = await page.evaluate(() => window.seabedViewer.connection.command('pause'));
        tGrab = paused.t;
        // The frames sent before the pause are drawn once the page shows the paused state.
        await until(5000, 'the page did not show the paused state', () =>
          page.evaluate(() => window.seabedViewer.state.paused));
        await framesDrawn(page, 2);
        const at = await page.evaluate(() => window.seabedViewer.linkScreenPoint('link3'));
        if (!at) throw new Error('link3 is not on the screen');
        const hit = await page.evaluate(([x, y]) => {
          const h = window.seabedViewer.scene.pick(x, y);
          return h ? h.link.urdfName : null;
        }, [at.x, at.y]);
        if (hit !== 'link3') throw new Error(`the middle of link3 on the screen picks ${hit}`);
        await page.mouse.move(at.x, at.y);
        await page.mouse.down();
        // 60 px on the screen: some 10 cm of drag, 15 N at the default gain.
        for (let i = 1; i <= 10; ++i) await page.mouse.move(at.x + 6 * i, at.y - 2 * i);
        const grabbed = await page.evaluate(() => !!window.seabedViewer.push.drag);
        await page.evaluate(() => window.seabedViewer.connection.command('resume'));
        if (!grabbed) throw new Error('pressing the button on link3 did not grab it');
        // Held for 0.5 s of simulated time, however fast the server runs.
        while (await page.evaluate((t) => window.seabedViewer.state.t < t + 0.5, tGrab)) {
          await page.mouse.move(at.x + 60, at.y - 20 + (pushes++ % 2));
          await framesDrawn(page, 1);
        }
        await page.screenshot({ path: path.join(artifacts, 'push.png') });
        await page.mouse.up();
      });
      const withPush = pushed.filter((f) => f.push);
      if (!withPush.length) throw new Error('no state frame reported the push: the server did not apply it');
      if (withPush.some((f) => f.push.body !== 'link3')) throw new Error(`the push went to ${withPush[0].push.body}`);
      // Compared from the grab on: before it the runs are the same run.
      const noise = maxDeviation(reference, repeat, tGrab, tEnd);
      const deviation = maxDeviation(reference, pushed, tGrab, tEnd);
      // Unpushed, the run repeats itself (fixed step, deterministic: noise is
      // what the two unpushed runs differ by). A push of tens of N on the soft
      // arm moves it by tenths of a radian; 0.02 rad is ~1 cm at the tool.
      const tolerance_rad = Math.max(0.02, 5 * noise);
      if (deviation < tolerance_rad) {
        throw new Error(`the pushed run differs from the unpushed one by only ${deviation.toFixed(4)} rad ` +
          `(needs ${tolerance_rad.toFixed(4)}; two unpushed runs differ by ${noise.toFixed(4)} rad)`);
      }
      const last = withPush[withPush.length - 1].push.force;
      return `grabbed at t = ${tGrab.toFixed(2)} s; max joint deviation ${deviation.toFixed(3)} rad (two unpushed runs: ${noise.toExponential(1)} rad); ${withPush.length} frames with a push, ` +
        `force [${last.map((x) => x.toFixed(1)).join(', ')}] N`;
    });

    await check('compare mode draws the second world\'s arm and series', 20000, async () => {
      const box = page.locator('[data-path="compare"] input');
      await box.check();
      const other = await until(10000, 'no state with a compare world after ticking compare', () => page.evaluate(() => {
        const v = window.seabedViewer;
        const c = v.state.compare;
        return c && c.q && v.scene.compareRobot.visible && v.plots.compare ? c.controller : null;
      }));
      // The translucent arm stands at the compare world's joint angles.
      const mismatch = await page.evaluate(() => {
        const v = window.seabedViewer;
        const q = v.state.compare.q;
        return Math.max(...v.hello.joints.map((j, i) => Math.abs(v.scene.compareRobot.joints[j].angle - q[i])));
      });
      if (mismatch > 1e-9) throw new Error(`the compare arm is ${mismatch} rad off the compare world's q`);
      // Both controllers' key figures side by side.
      const table = await until(5000, 'no table of both controllers\' figures in compare mode', () => page.evaluate(() => {
        const t = document.getElementById('compare-figures');
        if (!t) return null;
        return [...t.querySelectorAll('tr')].map((r) => [...r.children].map((c) => c.textContent));
      }));
      const heads = table[0].join(' ');
      if (!heads.includes('basic') || !heads.includes('extended')) throw new Error(`the compare table's heads are "${heads}"`);
      for (const row of ['peak', 'detection delay', 'false entries', 'RMS joint error']) {
        const r = table.find((cells) => cells[0].startsWith(row));
        if (!r || r.length !== 3) throw new Error(`the compare table has no row "${row}" with two values: ${JSON.stringify(table)}`);
      }
      if (!table.find((c) => c[0].startsWith('RMS'))[1].includes('mrad')) throw new Error('the RMS joint error has no value');
      await page.screenshot({ path: path.join(artifacts, 'compare.png') });
      await box.uncheck();
      await until(10000, 'the compare arm stayed after unticking compare', () => page.evaluate(() =>
        !window.seabedViewer.state.compare && !window.seabedViewer.scene.compareRobot.visible));
      return `second world with the ${other} controller, then off again`;
    });

    await check('the pause toggle pauses with an obvious PAUSED, step while paused, and resumes', 15000, async () => {
      const toggle = page.locator('[data-path="command.pause_toggle"] button');
      const step = page.locator('[data-path="command.step"] button');
      if (await step.isEnabled()) throw new Error('"step" is enabled while the run goes on');
      await toggle.click();
      const paused = await until(5000, 'the state did not report paused after the toggle',
        () => page.evaluate(() => (window.seabedViewer.state.paused ? window.seabedViewer.state : null)));
      const badge = await until(5000, 'the header does not show PAUSED', () => page.evaluate(() => {
        const b = document.getElementById('run-state');
        return b.dataset.state === 'paused' && b.textContent === 'PAUSED' && b.offsetWidth > 0
          ? { text: b.textContent, header: document.getElementById('pause-toggle').textContent } : null;
      }));
      if (!badge.header.includes('resume')) throw new Error(`the header's toggle says "${badge.header}" while paused`);
      const label = await toggle.textContent();
      if (!label.includes('resume')) throw new Error(`the panel's toggle says "${label}" while paused`);
      const still = await stateAfterARoundTrip(page);
      if (still.periods !== paused.periods) throw new Error(`paused, yet the run went on from ${paused.periods} to ${still.periods} periods`);
      await until(3000, '"step" is not enabled while paused', () => step.isEnabled());
      await step.click();
      // The panel steps 10 control periods; the run then stands still again.
      await until(5000, 'the state did not advance by 10 periods after "step"', () => page.evaluate((n) =>
        window.seabedViewer.state.periods >= n + 10, still.periods));
      const stepped = await stateAfterARoundTrip(page);
      if (stepped.periods - still.periods !== 10) throw new Error(`"step" advanced ${stepped.periods - still.periods} periods, not 10`);
      await page.locator('#pause-toggle').click();
      await until(5000, 'the state still reports paused after the header\'s toggle',
        () => page.evaluate(() => !window.seabedViewer.state.paused && document.getElementById('run-state').dataset.state !== 'paused'));
      return `paused at ${still.periods} periods ("${badge.text}"), stepped to ${stepped.periods}, resumed`;
    });

    await check('record, stop and download the recording as CSV', 20000, async () => {
      const button = (name) => page.locator(`[data-path="command.${name}"] button`);
      const t0 = await page.evaluate(() => window.seabedViewer.state.t);
      await button('record_start').click();
      await until(10000, 'the run did not go on by 0.5 s after "start recording"',
        () => page.evaluate((t) => window.seabedViewer.state.t > t + 0.5, t0));
      // The indicator shows while recording, with the recorded time.
      const rec = await until(5000, 'no REC indicator with its running time while recording', () => page.evaluate(() => {
        const b = document.getElementById('rec-badge');
        const m = /REC (\d+):(\d+\.\d)/.exec(b.textContent);
        return !b.classList.contains('hidden') && m && Number(m[1]) * 60 + Number(m[2]) >= 0.4 ? b.textContent : null;
      }));
      await button('record_stop').click();
      await until(5000, 'the REC indicator stayed after "stop recording"',
        () => page.evaluate(() => document.getElementById('rec-badge').classList.contains('hidden')));
      const [download] = await Promise.all([page.waitForEvent('download'), button('download').click()]);
      const name = download.suggestedFilename();
      if (!/^table_contact_\d{4}-\d\d-\d\d_\d\d-\d\d-\d\d\.csv$/.test(name)) {
        throw new Error(`the download is named "${name}", not after the scenario and the time`);
      }
      const file = path.join(artifacts, 'recording.csv');
      await download.saveAs(file);
      const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
      const header = lines[0].split(',');
      for (const column of ['t_s', 'q1_rad', 'tau_m1_Nm', 'f_ext_hat_x_N', 'tool_x_m', 'contact_mode']) {
        if (!header.includes(column)) throw new Error(`the downloaded CSV has no ${column} column: ${lines[0].slice(0, 120)}`);
      }
      const ts = lines.slice(1).map((l) => Number(l.split(',')[0]));
      // Every 10th control period of 1 ms: one row per 10 ms of simulated time.
      const span_s = ts[ts.length - 1] - ts[0];
      if (span_s < 0.3) throw new Error(`the downloaded CSV spans ${span_s.toFixed(3)} s, not the 0.5 s recorded`);
      if (Math.abs(ts.length - 1 - span_s / 0.01) > 2) {
        throw new Error(`the downloaded CSV has ${ts.length} rows over ${span_s.toFixed(3)} s, not one per 10 ms`);
      }
      return `"${rec}" while recording; ${name}: ${ts.length} rows over ${span_s.toFixed(2)} s of simulated time`;
    });

    await check('a change in one page shows in another', 50000, async () => {
      const other = await openViewer(browser, `${base}/`, 'page 2');
      const p = 'control.contact_hysteresis_N';
      // 0.1 of 0..20 N: 2 N, under the scenario's 4 N threshold (the release
      // level, threshold - hysteresis, must stay positive).
      const { before, shown } = await clickSlider(page, p, 0.1);
      await until(5000, `page 2 does not show ${p} = ${shown}`,
        () => other.evaluate(([path, v]) => window.seabedViewer.controls.value(path) === v, [p, shown]));
      const text = await other.locator(`[data-path="${p}"] input`).inputValue();
      if (Number(text) !== shown) throw new Error(`page 2's number box shows ${text}, not ${shown}`);
      await other.close();
      return `${p}: ${before} -> ${shown} in both`;
    });

    await check('a refused value snaps back and shows the server\'s reason', 15000, async () => {
      const p = 'control.contact_hysteresis_N';
      const before = (await getParams(base))[p];
      const threshold = (await getParams(base))['control.contact_threshold_N'];
      // 0.6 of 0..20 N: 12 N, above the 4 N threshold: no release level is left.
      const box = await page.locator(`[data-path="${p}"] .lil-slider`).boundingBox();
      await page.mouse.click(box.x + 0.6 * box.width, box.y + box.height / 2);
      const message = page.locator('#message');
      await until(5000, 'no error message appeared for the refused value',
        async () => (await message.isVisible()) && (await message.getAttribute('class')).split(' ').length === 1);
      const text = await message.textContent();
      const shown = await until(5000, `the slider did not snap back to ${before}`,
        () => page.evaluate(([q, b]) => {
          const c = window.seabedViewer.controls.params.get(q);
          return !c.pending && window.seabedViewer.controls.value(q) === b ? { v: b } : null;
        }, [p, before]));
      const after = (await getParams(base))[p];
      if (after !== before) throw new Error(`GET /api/params has ${after}, not the unchanged ${before}`);
      const paths = pathsIn(text);
      if (paths.length) throw new Error(`the reason shows a file system path (${paths.join(', ')}): "${text}"`);
      if (!/hysteresis/.test(text)) throw new Error(`the reason does not name the hysteresis: "${text}"`);
      return `12 N with a ${threshold} N threshold: back to ${shown.v} N, "${text}"`;
    });

    await check('a 2 N threshold shows a non-zero false-entry count', 40000, async () => {
      const p = 'control.contact_threshold_N';
      const h = 'control.contact_hysteresis_N';
      const before = await getParams(base);
      // The threshold row's logarithmic slider, as a person would set it.
      const slider = page.locator('#threshold-slider');
      const position = await page.evaluate(() => {
        const s = document.getElementById('threshold-slider');
        for (let x = 0; x <= Number(s.max); ++x) {
          s.value = String(x);
          s.dispatchEvent(new Event('input'));
          if (document.getElementById('threshold-value').value === '2.0') return x;
        }
        return null;
      });
      if (position == null) throw new Error('the threshold slider has no position for 2.0 N');
      await slider.fill(String(position));
      await slider.dispatchEvent('change');
      const applied = await until(5000, 'GET /api/params did not report a 2 N threshold', async () => {
        const v = await getParams(base);
        return v[p] === 2 ? v : null;
      });
      await page.evaluate(() => window.seabedViewer.connection.command('reset'));
      await postParams(base, { 'server.time_scale': 3 });
      // table_contact at 2 N: the estimate's noise in free motion passes the
      // threshold long before the arm touches the table.
      const shown = await until(25000, 'the page shows no false entry at a 2 N threshold', () => page.evaluate(() => {
        const f = document.querySelector('[data-figure="false-entries"] b');
        const e = document.querySelector('[data-figure="entries"] b');
        const st = window.seabedViewer.state;
        return f && Number(f.textContent) > 0 && st.t < 30
          ? { shown: Number(f.textContent), entries: Number(e.textContent), state: st.detection, t: st.t } : null;
      }));
      await page.screenshot({ path: path.join(artifacts, 'threshold_2N.png') });
      // The page shows the server's count (the stream's detection figures).
      const now = await page.evaluate(() => window.seabedViewer.state.detection);
      if (!(shown.shown <= now.false_entries && shown.shown >= 1)) {
        throw new Error(`the page shows ${shown.shown} false entries, the stream ${now.false_entries}`);
      }
      if (shown.entries < shown.shown) throw new Error(`${shown.entries} entries but ${shown.shown} false ones`);
      await postParams(base, { [p]: before[p], [h]: before[h], 'server.time_scale': 1 });
      return `threshold 2 N, hysteresis ${applied[h]} N: ${shown.shown} false of ${shown.entries} entries by t = ${shown.t.toFixed(2)} s`;
    });

    // hand_clamp, started paused and stepped: the same run every time.
    let handRun = null;
    await check('the safety panel shows the hand\'s limit, a PASS and the detection delay in hand_clamp', 60000, async () => {
      // The same scenario run headless, for its metrics.json (and the replay check).
      const out = path.join(artifacts, 'run_hand_clamp');
      const run = spawn(seabed, ['run', 'assets/scenarios/hand_clamp.json', '--out', out, '--csv-every', '10',
        '--set', 'duration_s=2.5'], { cwd: sourceRoot, stdio: 'ignore' });
      const runDone = new Promise((resolve) => run.on('exit', resolve));
      const hand = await startServer('assets/scenarios/hand_clamp.json', { extra: ['--paused'], logName: 'server_hand.log' });
      handRun = { server: hand, out };
      const hp = await openViewer(browser, `${hand.base}/`, 'hand page', { width: 1600, height: 1000 });
      handRun.page = hp;
      handRun.close = async () => {
        if (!hp.isClosed()) await hp.close();
        hand.kill('SIGKILL');
      };
      await postCommand(hand.base, 'step', { periods: 2500 });
      const code = await runDone;
      if (code !== 0 && code !== 1) throw new Error(`seabed run hand_clamp exited with ${code}`);
      const metrics = JSON.parse(fs.readFileSync(path.join(out, 'metrics.json'), 'utf8'));
      // The hand's limit from the body-region table itself.
      const table = JSON.parse(fs.readFileSync(path.join(sourceRoot, 'assets/safety/iso_ts_15066.json'), 'utf8'));
      const regions = table.regions || table.body_regions || table;
      const handRegion = Array.isArray(regions) ? regions.find((r) => r.name === 'hand') : regions.hand;
      const limit = handRegion && (handRegion.quasi_static_force_N ?? (handRegion.quasi_static && handRegion.quasi_static.force_N));
      if (!Number.isFinite(limit)) throw new Error('no quasi-static force for the hand in assets/safety/iso_ts_15066.json');
      const row = await until(10000, 'the safety panel has no row for the hand after the press', () => hp.evaluate(() => {
        const r = document.querySelector('[data-phantom="hand"]');
        const st = window.seabedViewer.state;
        return r && st.t >= 2.49 ? { text: r.innerText, verdict: r.querySelector('.verdict').textContent } : null;
      }));
      if (!row.text.includes(`limit ${limit} N`) || !row.text.includes(`${limit} N QS`)) {
        throw new Error(`the hand's row does not show its ${limit} N limit: "${row.text}"`);
      }
      if (!/^PASS/.test(row.verdict)) throw new Error(`the hand's verdict shows "${row.verdict}", not PASS`);
      const delay = await until(10000, 'the page shows no detection delay after the contact', () => hp.evaluate(() => {
        const b = document.querySelector('[data-figure="detection-delay"] b');
        return b && / ms$/.test(b.textContent) ? b.textContent : null;
      }));
      const want = metrics.detection.detection_delay_s;
      if (!(want >= 0)) throw new Error(`seabed run hand_clamp detected no contact (detection_delay_s ${want})`);
      // The stream's figure is the simulation thread's, over every period: the
      // same as the headless run's to the millisecond shown.
      if (delay !== `${(want * 1000).toFixed(0)} ms`) {
        throw new Error(`the page shows a detection delay of "${delay}", seabed run's metrics.json ${want} s`);
      }
      await hp.screenshot({ path: path.join(artifacts, 'hand_clamp_pass.png') });
      return `hand: limit ${limit} N, "${row.verdict}", detection delay ${delay} (seabed run: ${(want * 1000).toFixed(1)} ms)`;
    });

    // The badge follows the stream's supervisor.mode: armed in free motion,
    // contact mode on the hand, disarmed (switched off) when the supervisor
    // is turned off; each as the page's latest state frame says.
    await check('the supervisor badge shows the mode the stream carries', 60000, async () => {
      if (!handRun || !handRun.page) throw new Error('the hand_clamp page did not open');
      const { server: hand, page: hp } = handRun;
      const kText = { armed: /^ARMED$/, contact: /^CONTACT$/, disarmed: /^DISARMED — switched off$/ };
      // Steps, then waits until the page shows the frame of the new time.
      const badgeAfter = async (periods) => {
        const ack = await postCommand(hand.base, 'step', { periods });
        return until(10000, `the page did not show the state of t = ${ack.t} s`, () => hp.evaluate((t) => {
          const st = window.seabedViewer.state;
          const b = document.getElementById('contact-mode');
          return st.t >= t - 1e-9 && b.dataset.mode === (st.supervisor && st.supervisor.mode)
            ? { t: st.t, mode: st.supervisor.mode, reason: st.supervisor.reason, text: b.textContent,
              cls: b.className, colour: getComputedStyle(b).backgroundColor } : null;
        }, ack.t));
      };
      await postCommand(hand.base, 'reset');
      const seen = [];
      const expectBadge = (shown, mode) => {
        if (shown.mode !== mode) throw new Error(`at t = ${shown.t} s the stream says ${shown.mode} (${shown.reason}), not ${mode}`);
        if (!kText[mode].test(shown.text)) throw new Error(`the badge says "${shown.text}" for ${mode}`);
        // on/off keeps saying whether contact mode holds.
        if (shown.cls.split(' ').includes('on') !== (mode === 'contact')) throw new Error(`the badge's class is "${shown.cls}" for ${mode}`);
        seen.push(`${shown.t.toFixed(2)} s "${shown.text}" (${shown.colour})`);
      };
      // Free motion above the hand, then pressing it (contact mode holds it).
      expectBadge(await badgeAfter(500), 'armed');
      expectBadge(await badgeAfter(2000), 'contact');
      await postParams(hand.base, { 'control.contact_mode': false });
      expectBadge(await badgeAfter(10), 'disarmed');
      await hp.screenshot({ path: path.join(artifacts, 'badge_disarmed.png') });
      await postParams(hand.base, { 'control.contact_mode': true });
      const again = await badgeAfter(10);
      if (again.mode === 'disarmed') throw new Error(`switched on again, the stream still says disarmed (${again.reason})`);
      // A 5 degree motor offset error (issue 11 case 1; restarts the run):
      // the biased estimate is a start-up fault, and with its tare put off
      // past the clamp the supervisor is still disarmed when the hand is
      // clamped. The banner says so exactly when the stream's alarm does.
      await postParams(hand.base, { 'model_errors.motor_offset_deg': 5, 'control.detector.tare_settle_s': 60 });
      let biased;
      try {
        await badgeAfter(2100);
        biased = await until(5000, 'the banner does not follow the stream\'s contact-while-disarmed alarm', () => hp.evaluate(() => {
          const st = window.seabedViewer.state;
          const a = document.getElementById('alarm');
          const at = st.alarms && st.alarms.contact_while_disarmed_s;
          const says = !a.classList.contains('hidden') && a.textContent.includes('A TRUE CONTACT WHILE THE SUPERVISOR WAS DISARMED');
          return says === Number.isFinite(at) ? { at, text: a.textContent, badge: document.getElementById('contact-mode').textContent } : null;
        }));
        if (Number.isFinite(biased.at)) await hp.screenshot({ path: path.join(artifacts, 'contact_while_disarmed.png') });
      } finally {
        await postParams(hand.base, { 'model_errors.motor_offset_deg': 0, 'control.detector.tare_settle_s': 0.05 });
      }
      if (!Number.isFinite(biased.at)) throw new Error(`no contact while disarmed in the stream with the tare put off ("${biased.badge}")`);
      seen.push(Number.isFinite(biased.at) ? `5° offset: "${biased.badge}", "${biased.text.trim()}"`
        : `5° offset: no contact while disarmed in the stream, none on the banner ("${biased.badge}")`);
      return seen.join('; ');
    });

    await check('the alarm shows when a push drives the hand over its limit', 120000, async () => {
      if (!handRun || !handRun.page) throw new Error('the hand_clamp page did not open');
      const { server: hand, page: hp } = handRun;
      // Pushes on the forearm near the wrist, repeated before each step of
      // 25 periods (a push holds for 0.5 s of wall time: on a busy machine a
      // gap may end one early, so a run is not always the same). A few
      // directions, from the hand pressed at t = 2 s to the lift (6 s); the
      // check needs one that drives the hand over its limit.
      let over = null;
      for (const force of [[-35, 0, -35], [50, 0, 0], [35, 0, -35]]) {
        await postCommand(hand.base, 'reset');
        await postCommand(hand.base, 'step', { periods: 2000 });
        for (let k = 0; k < 160 && !over; ++k) {
          await postCommand(hand.base, 'push', { body: 'link3', force, point: [0, 0, 0.3] });
          await postCommand(hand.base, 'step', { periods: 25 });
          const st = await getState(hand.base);
          const ph = st.phantoms.find((p) => p.name === 'hand');
          if (ph.first_over_limit_s != null) over = { t: st.t, ph, force };
        }
        if (over) break;
      }
      if (!over) throw new Error('no push drove the hand over its limit: the check of the alarm needs one');
      const alarm = await until(5000, 'no alarm banner while the hand is over its limit', () => hp.evaluate(() => {
        const a = document.getElementById('alarm');
        return !a.classList.contains('hidden') && /LIMIT EXCEEDED — hand/.test(a.textContent) && document.body.classList.contains('alarm')
          ? a.textContent : null;
      }));
      const shown = await hp.evaluate(() => {
        const v = window.seabedViewer;
        const e = v.scene.phantoms.get('hand');
        return {
          red: e && e.over && e.material.color.getHex() === 0xff1f1f,
          verdict: document.querySelector('[data-phantom="hand"] .verdict').textContent,
          label: e && e.label.element.className,
        };
      });
      if (!shown.red) throw new Error(`the hand phantom is not drawn red (${JSON.stringify(shown)})`);
      if (!/FAIL|OVER/.test(shown.verdict)) throw new Error(`the hand's verdict shows "${shown.verdict}"`);
      await hp.screenshot({ path: path.join(artifacts, 'alarm.png') });
      // The 3D view still shows the scene (drawn on changes only).
      const view = await pngStats(hp, await hp.locator('#canvas-host canvas').screenshot());
      if (view.stddev < 3) throw new Error(`the 3D view is blank during the alarm (luminance std dev ${view.stddev.toFixed(2)})`);
      // Latched: once the excursion and the view's 2 s hold after it are
      // over (the push ended; the arm lifts off the hand by 5.5 s), the
      // banner still says so, until the run restarts. Stepped 0.5 s at a
      // time until the page's frame shows the hand within its limit and
      // out of the hold.
      await postCommand(hand.base, 'push_end');
      let latched = null;
      for (let k = 0; k < 20 && !latched; ++k) {
        const late = await postCommand(hand.base, 'step', { periods: 500 });
        const shown = await until(10000, `the page did not show the state of t = ${late.t} s`, () => hp.evaluate((t) => {
          const v = window.seabedViewer;
          const a = document.getElementById('alarm');
          const ph = v.state.phantoms.find((p) => p.name === 'hand');
          return v.state.t >= t - 1e-9 ? {
            shown: !a.classList.contains('hidden'), kind: a.dataset.kind, text: a.textContent, quiet: !ph.over_limit && !ph.alarm,
            frame: document.body.classList.contains('alarm'), t: v.state.t, force: ph.force_N,
          } : null;
        }, late.t));
        if (shown.quiet) latched = shown;
      }
      if (!latched) throw new Error('the hand stayed over its limit, or in the alarm\'s hold, for 10 s after the push');
      // The page's text follows its newest frame at the next animation frame.
      const banner = () => hp.evaluate(() => {
        const a = document.getElementById('alarm');
        return { shown: !a.classList.contains('hidden'), kind: a.dataset.kind, text: a.textContent, frame: document.body.classList.contains('alarm') };
      });
      try {
        await until(5000, 'no latched banner', async () => {
          const b = await banner();
          return b.shown && b.kind === 'latched' && /LIMIT EXCEEDED — hand: peak \d+ N over its 140 N/.test(b.text) && !b.frame;
        });
      } catch (e) {
        throw new Error(`at t = ${latched.t} s (hand ${latched.force.toFixed(1)} N, within its limit and out of the hold) ` +
          `the banner is ${JSON.stringify(await banner())}, not latched (the view's red frame off)`);
      }
      await hp.screenshot({ path: path.join(artifacts, 'alarm_latched.png') });
      await hp.locator('#run-again').click();
      await until(10000, 'the alarm banner stayed after "run again"', () => hp.evaluate(() => {
        const st = window.seabedViewer.state;
        return st.t < 0.5 && document.getElementById('alarm').classList.contains('hidden');
      }));
      return `push [${over.force}] N on link3: ${over.ph.peak_force_N.toFixed(0)} N at t = ${over.ph.first_over_limit_s.toFixed(3)} s; "${alarm.trim()}"; ` +
        `still at t = ${latched.t.toFixed(2)} s with ${latched.force.toFixed(1)} N on the hand; gone after "run again"`;
    });
    if (handRun && handRun.close) await handRun.close();
    else if (handRun) handRun.server.kill('SIGKILL');

    await check('a page opened after the run ended starts it again, and "run again" restarts it', 60000, async () => {
      const short = await startServer('assets/scenarios/pick.json', { extra: ['--set', 'duration_s=1.5'], logName: 'server_short.log' });
      let sp = null;
      try {
        await until(20000, 'the short run did not end', async () => (await (await fetch(`${short.base}/healthz`)).json()).sim_time_s > 1.7);
        sp = await openViewer(browser, `${short.base}/`, 'late page', { width: 1280, height: 720 });
        // The first frames it gets are from the start again (however long the
        // page took to load).
        let first;
        try {
          first = await until(10000, 'the page opened after the end does not show the run from its start',
            // An object: the earliest time is often exactly 0, which until() would take for "not yet".
            () => sp.evaluate(() => (window.seabedEarliestT < 1.0 ? { t: window.seabedEarliestT } : null)));
        } catch (e) {
          const seen = await sp.evaluate(() => window.seabedWsLog.join('; '));
          const now = (await (await fetch(`${short.base}/healthz`)).json()).sim_time_s;
          throw new Error(`${e.message}; the server is at t = ${now} s; the page's WebSocket: ${seen}`);
        }
        const over = await until(20000, 'no lasting "RUN OVER" state at the end of the run', () => sp.evaluate(() => {
          const b = document.getElementById('run-state');
          const box = document.getElementById('run-over');
          return b.dataset.state === 'over' && !box.classList.contains('hidden') ? b.textContent : null;
        }));
        // It lasts: still there a simulated second later (the run goes on
        // holding its last reference).
        const tOver = await sp.evaluate(() => window.seabedViewer.state.t);
        await until(10000, 'the run did not go on after its end', () => sp.evaluate((t) =>
          window.seabedViewer.state.t > t + 1.0, tOver));
        await framesDrawn(sp, 1);
        const lasting = await sp.evaluate(() => document.getElementById('run-state').dataset.state);
        if (lasting !== 'over') throw new Error(`the "run over" state went away by itself (now ${lasting})`);
        await sp.screenshot({ path: path.join(artifacts, 'run_over.png') });
        // The restarted run is 1.5 s long: on a loaded machine a poll may
        // come only after it is over again. So the page notes what it saw
        // from the click on: the earliest state frame's time, and the run's
        // state turning to running with the restarted run's frames.
        await sp.evaluate(() => {
          window.seabedEarliestT = Infinity;
          window.seabedSeenRunning = null;
          const badge = document.getElementById('run-state');
          new MutationObserver(() => {
            const st = window.seabedViewer.state;
            if (badge.dataset.state === 'running' && !st.run_over && st.t < 1.5 && window.seabedSeenRunning == null) {
              window.seabedSeenRunning = st.t;
            }
          }).observe(badge, { attributes: true, attributeFilter: ['data-state'] });
        });
        await sp.locator('#run-over-again').click();
        const again = await until(10000, '"run it again" did not start the run from t = 0', () => sp.evaluate(() =>
          (window.seabedEarliestT < 0.5 && window.seabedSeenRunning != null
            ? { t: window.seabedEarliestT, running: window.seabedSeenRunning } : null)));
        return `opened at t > 1.7 s: shown from t = ${first.t.toFixed(2)} s; "${over}" lasted; run again from t = ${again.t.toFixed(2)} s ` +
          `(running at t = ${again.running.toFixed(2)} s)`;
      } finally {
        if (sp && !sp.isClosed()) await sp.close();
        short.kill('SIGKILL');
      }
    });

    // Two page loads (each allowed 40 s by openViewer) and the reach checks.
    await check('at 800x600 and 1280x720 the 3D view keeps half the width and every control is reachable', 120000, async () => {
      const out = [];
      for (const [w, hgt] of [[1280, 720], [800, 600]]) {
        const lp = await openViewer(browser, `${base}/`, `page ${w}x${hgt}`, { width: w, height: hgt });
        try {
        await lp.screenshot({ path: path.join(artifacts, `layout_${w}x${hgt}.png`) });
        const box = await lp.evaluate(() => {
          const r = (id) => document.getElementById(id).getBoundingClientRect();
          return { view: r('view'), side: r('side'), width: innerWidth };
        });
        const stacked = box.view.bottom <= box.side.top + 1;
        const share = box.view.width / box.width;
        if (!(share >= 0.5 || stacked)) {
          throw new Error(`${w}x${hgt}: the 3D view is ${box.view.width.toFixed(0)} px of ${box.width} (${(100 * share).toFixed(0)} %) and not above the plots`);
        }
        const reach = await unreachableControls(lp);
        if (reach.bad.length) throw new Error(`${w}x${hgt}: controls out of reach: ${reach.bad.join('; ')}`);
        if (reach.page.scrollWidth > w || reach.page.scrollHeight > hgt) {
          throw new Error(`${w}x${hgt}: the page is ${reach.page.scrollWidth}x${reach.page.scrollHeight}: it scrolls`);
        }
        out.push(`${w}x${hgt}: view ${(100 * share).toFixed(0)} % wide, ${reach.count} controls reachable`);
        } finally {
          await lp.close();
        }
      }
      return out.join('; ');
    });

    await check('with --token the page passes ?token= on to every request', 50000, async () => {
      const token = 'viewer-test-token';
      const guarded = await startServer('assets/scenarios/pick.json', { extra: ['--token', token], logName: 'server_token.log' });
      try {
        const refused = await fetch(`${guarded.base}/api/info`);
        if (refused.status !== 401) throw new Error(`GET /api/info without the token: HTTP ${refused.status}, not 401`);
        const tokenPage = await openViewer(browser, `${guarded.base}/?token=${token}`, 'token page');
        await tokenPage.close();
      } finally {
        guarded.kill('SIGKILL');
      }
      return 'the viewer loaded the arm and got state frames; without the token the API answers 401';
    });

    await check('a timeseries.csv of seabed run replays with the slider', 60000, async () => {
      const out = path.join(artifacts, 'run_table_contact');
      // 3 s: table_contact enters contact mode at about 2.4 s.
      const run = spawn(seabed, ['run', 'assets/scenarios/table_contact.json', '--out', out, '--csv-every', '10',
        '--set', 'duration_s=3'],
        { cwd: sourceRoot, stdio: 'ignore' });
      const code = await new Promise((resolve) => run.on('exit', resolve));
      if (code !== 0) throw new Error(`seabed run table_contact exited with ${code}`);
      const csv = path.join(out, 'timeseries.csv');
      const lines = fs.readFileSync(csv, 'utf8').trim().split('\n');
      const header = lines[0].split(',');
      const rows = lines.slice(1).map((l) => l.split(',').map(Number));
      const col = (name) => {
        const i = header.indexOf(name);
        if (i < 0) throw new Error(`${csv} has no column ${name}`);
        return i;
      };
      const modeCol = col('contact_mode');
      const inContact = rows.findIndex((r) => r[modeCol] === 1);
      if (inContact < 0) throw new Error(`${csv}: the run never entered contact mode`);
      await page.setInputFiles('#replay-file', csv);
      const slider = page.locator('#replay-slider');
      await until(5000, 'the replay slider did not cover the file\'s rows',
        async () => Number(await slider.getAttribute('max')) === rows.length - 1);
      const shownAt = async (k) => {
        await slider.fill(String(k));
        return page.evaluate(() => {
          const v = window.seabedViewer;
          return {
            q: v.hello.joints.map((j) => v.scene.robot.joints[j].angle),
            badge: document.getElementById('contact-mode').className,
            time: document.getElementById('replay-time').textContent,
          };
        });
      };
      // The arm shows the row's joint angles (to the CSV's printed digits).
      const expectRow = (k, shown) => {
        for (let j = 0; j < shown.q.length; ++j) {
          const want = rows[k][col(`q${j + 1}_rad`)];
          if (Math.abs(shown.q[j] - want) > 1e-9) {
            throw new Error(`row ${k}: joint ${j + 1} shows ${shown.q[j]}, the file has ${want}`);
          }
        }
        const t = rows[k][col('t_s')].toFixed(3);
        if (!shown.time.includes(`t = ${t} s`)) throw new Error(`row ${k}: the replay bar says "${shown.time}", not t = ${t} s`);
      };
      const during = await shownAt(inContact);
      expectRow(inContact, during);
      if (!during.badge.split(' ').includes('on')) throw new Error(`at row ${inContact} (contact mode in the file) the badge is "${during.badge}"`);
      await page.screenshot({ path: path.join(artifacts, 'replay.png') });
      const start = await shownAt(0);
      expectRow(0, start);
      if (start.badge.split(' ').includes('on')) throw new Error('at row 0 the badge still shows contact mode');
      // The run's metrics.json beside it: its verdict and detection figures.
      const metrics = JSON.parse(fs.readFileSync(path.join(out, 'metrics.json'), 'utf8'));
      await page.setInputFiles('#replay-metrics', path.join(out, 'metrics.json'));
      const verdict = await until(5000, 'the replay shows no verdict from metrics.json', () => page.evaluate(() => {
        const v = document.querySelector('[data-figure="run-verdict"] b');
        return v ? v.textContent : null;
      }));
      if (verdict !== String(metrics.verdict).toUpperCase()) throw new Error(`the replay shows "${verdict}", metrics.json says ${metrics.verdict}`);
      const entries = await page.evaluate(() => document.querySelector('[data-figure="entries"] b').textContent);
      if (entries !== String(metrics.detection.contact_mode_entries)) {
        throw new Error(`the replay shows ${entries} entries, metrics.json ${metrics.detection.contact_mode_entries}`);
      }
      await page.locator('#replay-exit').click();
      await until(5000, 'the viewer did not return to the live stream after "back to live"',
        () => page.evaluate(() => !window.seabedViewer.replay.active));
      return `${rows.length} rows; contact mode from t = ${rows[inContact][col('t_s')]} s shown at the slider; verdict ${verdict}, ${entries} entries`;
    });

    await check('seabed serve --replay draws the scene, its threshold lines and the run\'s verdicts', 40000, async () => {
      if (!handRun) throw new Error('no hand_clamp run to replay');
      const metrics = JSON.parse(fs.readFileSync(path.join(handRun.out, 'metrics.json'), 'utf8'));
      const rs = await startServer('', { extra: ['--replay', handRun.out], logName: 'server_replay.log' });
      let rp = null;
      try {
        rp = await openViewer(browser, `${rs.base}/`, 'replay page', { width: 1600, height: 1000 }, { live: false });
        const shown = await until(15000, 'the replay page does not show the recorded run', () => rp.evaluate(() => {
          const v = window.seabedViewer;
          const row = document.querySelector('[data-phantom="hand"] .verdict');
          const verdict = document.querySelector('[data-figure="run-verdict"] b');
          return v.replay.active && row && verdict ? {
            objects: [...v.scene.objects.keys()],
            phantom: v.scene.phantoms.has('hand'),
            row: row.textContent,
            verdict: verdict.textContent,
            delay: document.querySelector('[data-figure="detection-delay"] b').textContent,
            threshold: v.plots.force.latest(v.plots.force.series.findIndex((x) => x.label === 'threshold')),
          } : null;
        }));
        const k90 = Math.floor(await rp.evaluate(() => window.seabedViewer.replay.frames.length * 0.9));
        await rp.locator('#replay-slider').fill(String(k90));
        await until(5000, 'the replay did not move to the slider', () => rp.evaluate((k) => window.seabedViewer.replay.k === k, k90));
        await framesDrawn(rp, 1);
        await rp.screenshot({ path: path.join(artifacts, 'replay_server.png') });
        for (const name of ['table', 'hand']) {
          if (!shown.objects.includes(name)) throw new Error(`the replay draws no ${name} (objects: ${shown.objects.join(', ')})`);
        }
        if (!shown.phantom) throw new Error('the replay does not draw the hand as a phantom');
        const want = metrics.safety.find((x) => x.name === 'hand');
        if (shown.row !== (want.pass ? 'PASS' : 'FAIL')) throw new Error(`the hand's verdict shows "${shown.row}", metrics.json pass = ${want.pass}`);
        if (shown.verdict !== String(metrics.verdict).toUpperCase()) throw new Error(`the run verdict shows "${shown.verdict}", metrics.json ${metrics.verdict}`);
        if (shown.delay !== `${(metrics.detection.detection_delay_s * 1000).toFixed(0)} ms`) {
          throw new Error(`the replay shows a detection delay of "${shown.delay}", metrics.json ${metrics.detection.detection_delay_s} s`);
        }
        const scenario = JSON.parse(fs.readFileSync(path.join(sourceRoot, 'assets/scenarios/hand_clamp.json'), 'utf8')
          .replace(/^\s*\/\/.*$/gm, ''));
        if (shown.threshold !== scenario.control.contact_threshold_N) {
          throw new Error(`the replay's threshold line is at ${shown.threshold} N, the scenario's threshold ${scenario.control.contact_threshold_N} N`);
        }
        return `objects ${shown.objects.join(', ')}; hand ${shown.row}; run ${shown.verdict}; delay ${shown.delay}; threshold ${shown.threshold} N`;
      } finally {
        if (rp && !rp.isClosed()) await rp.close();
        rs.kill('SIGKILL');
      }
    });

    await check('no page text, tooltip or server error shows a file system path', 10000, async () => {
      const texts = [...closedTexts];
      for (const p of pages) texts.push({ name: p.name, text: await pageTexts(p) });
      const found = [];
      for (const { name, text } of texts) {
        const paths = pathsIn(text);
        if (paths.length) found.push(`${name}: ${[...new Set(paths)].join(', ')}`);
      }
      if (found.length) throw new Error(`file system paths on pages: ${found.join('; ')}`);
      return `${texts.length} pages (${texts.reduce((a, t) => a + t.text.length, 0)} characters) without a path`;
    });

    await check('the page reconnects when the server restarts', 30000, async () => {
      const ports = server.ports;
      const exited = new Promise((resolve) => server.once('exit', resolve));
      serverDownOnPurpose = true;
      server.kill('SIGTERM');
      await withTimeout(10000, 'seabed serve did not stop on SIGTERM', exited);
      const exitCode = server.exitCode;
      const badge = page.locator('#connection');
      await until(5000, 'the #connection badge did not leave "connected" with the server gone',
        async () => !(await badge.getAttribute('class')).split(' ').includes('connected'));
      const shownWhileDown = await badge.textContent();
      server = await startServer('assets/scenarios/pick.json', { ports, append: true });
      await until(15000, 'the #connection badge did not return to "connected"',
        async () => (await badge.getAttribute('class')).split(' ').includes('connected'));
      serverDownOnPurpose = false;
      await until(5000, 'no hello for the restarted server\'s scenario (pick)',
        () => page.evaluate(() => window.seabedViewer.hello.scenario.name === 'pick'));
      const t = await until(5000, 'no state frames from the restarted server',
        () => page.evaluate(() => {
          const st = window.seabedViewer.state;
          return st.t < 5 ? { t: st.t } : null;
        }));
      return `server stopped (exit ${exitCode}); "${shownWhileDown}" while down, then connected again (t = ${t.t.toFixed(2)} s)`;
    });

    if (consoleErrors.length) {
      results.push({ name: 'no console errors', ok: false });
      console.log(`FAIL - console errors on the pages:\n  ${consoleErrors.join('\n  ')}`);
    } else {
      results.push({ name: 'no console errors', ok: true });
      console.log('ok - no console errors');
    }
  } finally {
    await browser.close();
    stopServers();
  }
  const failed = results.filter((r) => !r.ok).length;
  if (failed) console.log(`server log (last lines):\n  ${serverLog.join('\n  ')}`);
  console.log(`viewer: ${results.length - failed} passed, ${failed} failed (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
  return failed ? 1 : 0;
}

const overall = setTimeout(() => {
  console.log(`FAIL: the browser test did not finish within ${kTotalTimeout_ms / 1000} s`);
  stopServers();
  process.exit(1);
}, kTotalTimeout_ms);

main().then((code) => {
  clearTimeout(overall);
  process.exit(code);
}, (e) => {
  clearTimeout(overall);
  console.log(`FAIL: ${e.stack || e.message}`);
  if (serverLog.length) console.log(`server log (last lines):\n  ${serverLog.join('\n  ')}`);
  stopServers();
  process.exit(1);
});
