#!/usr/bin/env python3
"""Soak test of `seabed serve` (python3 standard library only).

Starts `seabed serve --port 0 --loop` as a child and, for --minutes, keeps:
  - --clients WebSocket clients reading the stream (inter-frame intervals),
  - one client that sends a `set` every --set-interval-ms and times its ack,
  - one client that stops reading after its handshake (a stalled tab),
  - --slowloris HTTP connections that send a partial request and then one
    header line every 2 s (reopened when the server closes them),
  - a /healthz probe every second (answer time).
Every 5 s it samples the server's VmRSS from /proc/PID/status. At the end it
prints the RSS slope (least squares, MiB/min; over the whole run and after
the --warmup-s), the pacing p99 (|interval between state frames - 1/stream
rate| at the clients, and the simulation thread's own from /api/stats), the
set-to-ack p99, the /healthz answer times and what the server wrote on stderr.

  scripts/soak_serve.py build/app/seabed --minutes 10
"""
import argparse
import base64
import json
import os
import re
import select
import socket
import struct
import subprocess
import sys
import threading
import time
import urllib.request


def percentile(values, q):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def slope_per_min(samples):
    """Least-squares slope of (t [s], MiB) in MiB per minute."""
    if len(samples) < 2:
        return float("nan")
    n = len(samples)
    mt = sum(t for t, _ in samples) / n
    mv = sum(v for _, v in samples) / n
    var = sum((t - mt) ** 2 for t, _ in samples)
    cov = sum((t - mt) * (v - mv) for t, v in samples)
    return 60.0 * cov / var if var > 0 else float("nan")


class WebSocket:
    """A minimal RFC 6455 client: text frames, pings, close."""

    def __init__(self, port, rcvbuf=None):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if rcvbuf:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("handshake: connection closed")
            self.buf += chunk
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        if not head.startswith(b"HTTP/1.1 101"):
            raise ConnectionError("handshake refused: " + head.split(b"\r\n")[0].decode())
        self.lock = threading.Lock()

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("closed")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def send(self, text, opcode=1):
        data = text.encode() if isinstance(text, str) else text
        mask = os.urandom(4)
        n = len(data)
        if n < 126:
            header = struct.pack("!BB", 0x80 | opcode, 0x80 | n)
        elif n < 65536:
            header = struct.pack("!BBH", 0x80 | opcode, 0x80 | 126, n)
        else:
            header = struct.pack("!BBQ", 0x80 | opcode, 0x80 | 127, n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
        with self.lock:
            self.sock.sendall(header + mask + masked)

    def next(self):
        """The next text message (bytes), answering pings; None on close."""
        message = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack("!H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack("!Q", self._read(8))[0]
            payload = self._read(n)
            opcode = b0 & 0x0F
            if opcode == 8:
                return None
            if opcode == 9:
                self.send(payload, opcode=10)
                continue
            if opcode in (0, 1):
                message += payload
                if b0 & 0x80:
                    return message

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("seabed", nargs="?", default="build/app/seabed")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--slowloris", type=int, default=20)
    ap.add_argument("--stream-hz", type=float, default=60.0)
    ap.add_argument("--set-interval-ms", type=float, default=50.0)
    ap.add_argument("--warmup-s", type=float, default=120.0,
                    help="RSS slope also from this time on (the 60 s recording ring fills first)")
    args = ap.parse_args()

    log = open(f"/tmp/soak_serve_{os.getpid()}.err", "w+")
    server = subprocess.Popen([args.seabed, "serve", "--port", "0", "--loop", "--stream-hz", str(args.stream_hz)],
                              stdout=subprocess.PIPE, stderr=log, text=True)
    try:
        line = server.stdout.readline()
        m = re.search(r"http://127\.0\.0\.1:(\d+)/ \(WebSocket ws://127\.0\.0\.1:(\d+)/\)", line)
        if not m:
            sys.exit(f"soak: seabed serve printed no address: {line!r}")
        http_port, ws_port = int(m.group(1)), int(m.group(2))
        run(args, server, http_port, ws_port)
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
        log.seek(0)
        text = log.read()
        log.close()
        os.remove(log.name)
        lines = text.splitlines()
        print(f"server stderr: {len(text)} bytes, {len(lines)} lines" +
              ("" if not lines else "; first: " + lines[0][:200]))


def run(args, server, http_port, ws_port):
    stop = threading.Event()
    start = time.monotonic()
    end = start + 60.0 * args.minutes
    intervals = []          # |dt - 1/hz| per state frame after the first, all clients [s]
    acks = []               # set-to-ack [s]
    healthz = []            # /healthz answer time [s]
    healthz_failures = [0]
    rss = []                # (t [s], MiB)
    pacing = []             # /api/stats pacing_error p99 per sample [s]
    errors = []
    lock = threading.Lock()
    period = 1.0 / args.stream_hz

    def reader(index):
        try:
            ws = WebSocket(ws_port)
        except Exception as e:  # noqa: BLE001 (a report, not a crash)
            errors.append(f"reader {index}: {e}")
            return
        ws.sock.settimeout(5.0)
        last = None
        mine = []
        try:
            while not stop.is_set():
                msg = ws.next()
                if msg is None:
                    errors.append(f"reader {index}: server closed")
                    break
                if b'"type":"state"' in msg:
                    now = time.monotonic()
                    if last is not None:
                        mine.append(abs((now - last) - period))
                    last = now
                    if len(mine) >= 1000:
                        with lock:
                            intervals.extend(mine)
                        mine = []
        except Exception as e:  # noqa: BLE001
            if not stop.is_set():
                errors.append(f"reader {index}: {e}")
        with lock:
            intervals.extend(mine)
        ws.close()

    def setter():
        try:
            ws = WebSocket(ws_port)
        except Exception as e:  # noqa: BLE001
            errors.append(f"setter: {e}")
            return
        ws.sock.settimeout(5.0)
        sent = {}
        next_id = 0

        def receive():
            try:
                while not stop.is_set():
                    msg = ws.next()
                    if msg is None:
                        break
                    if b'"type":"ack"' in msg or b'"type":"error"' in msg:
                        now = time.monotonic()
                        m = json.loads(msg)
                        t = sent.pop(m.get("id"), None)
                        if t is not None:
                            with lock:
                                acks.append(now - t)
                        if m.get("type") == "error":
                            errors.append("set refused: " + m.get("message", "")[:200])
            except Exception as e:  # noqa: BLE001
                if not stop.is_set():
                    errors.append(f"setter receive: {e}")

        rx = threading.Thread(target=receive, daemon=True)
        rx.start()
        while not stop.is_set():
            next_id += 1
            value = 5.0 + (next_id % 2)
            sent[next_id] = time.monotonic()
            try:
                ws.send(json.dumps({"type": "set", "id": next_id, "path": "control.contact_threshold_N",
                                    "value": value}))
            except OSError as e:
                errors.append(f"setter send: {e}")
                break
            time.sleep(args.set_interval_ms / 1000.0)
        rx.join(timeout=6)
        ws.close()

    def slowloris():
        conns = []
        n = 0
        while not stop.is_set():
            while len(conns) < args.slowloris:
                try:
                    s = socket.create_connection(("127.0.0.1", http_port), timeout=2)
                    s.sendall(f"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:{http_port}\r\n".encode())
                    conns.append(s)
                except OSError:
                    break
            alive = []
            for s in conns:
                try:
                    r, _, _ = select.select([s], [], [], 0)
                    if r and not s.recv(4096):
                        s.close()
                        continue
                    s.sendall(f"X-Slow-{n}: 1\r\n".encode())
                    alive.append(s)
                except OSError:
                    s.close()
            conns = alive
            n += 1
            stop.wait(2.0)
        for s in conns:
            s.close()

    def get(path, timeout=5):
        with urllib.request.urlopen(f"http://127.0.0.1:{http_port}{path}", timeout=timeout) as r:
            return r.read()

    threads = [threading.Thread(target=reader, args=(i,), daemon=True) for i in range(args.clients)]
    threads += [threading.Thread(target=setter, daemon=True), threading.Thread(target=slowloris, daemon=True)]
    stalled = WebSocket(ws_port, rcvbuf=4096)  # never read
    for t in threads:
        t.start()
    get("/api/stats")  # resets the pacing window
    next_sample = start
    while time.monotonic() < end and server.poll() is None:
        now = time.monotonic()
        t0 = time.monotonic()
        try:
            get("/healthz", timeout=5)
            healthz.append(time.monotonic() - t0)
        except Exception:  # noqa: BLE001
            healthz_failures[0] += 1
        if now >= next_sample:
            with open(f"/proc/{server.pid}/status") as f:
                kib = int(re.search(r"VmRSS:\s+(\d+)", f.read()).group(1))
            rss.append((now - start, kib / 1024.0))
            try:
                st = json.loads(get("/api/stats"))
                p = st.get("pacing_error", {}).get("p99_s")
                if p is not None:
                    pacing.append(p)
            except Exception as e:  # noqa: BLE001
                errors.append(f"stats: {e}")
            next_sample += 5.0
        time.sleep(max(0.0, 1.0 - (time.monotonic() - now)))
    stop.set()
    for t in threads:
        t.join(timeout=10)
    stalled.close()
    if server.poll() is not None:
        errors.append(f"server exited with {server.returncode}")

    wall = time.monotonic() - start
    late = [(t, v) for t, v in rss if t >= args.warmup_s]
    print(f"soak: {wall / 60:.1f} min, {args.clients} reading clients, 1 setter every {args.set_interval_ms:g} ms, "
          f"1 stalled reader, {args.slowloris} slowloris connections, stream {args.stream_hz:g} Hz")
    if rss:
        print(f"RSS: {rss[0][1]:.1f} MiB at start, {rss[-1][1]:.1f} MiB at end, max {max(v for _, v in rss):.1f}; "
              f"slope {slope_per_min(rss):.3f} MiB/min over the run, "
              f"{slope_per_min(late):.3f} MiB/min after {args.warmup_s:g} s ({len(late)} samples)")
    print(f"pacing at the clients (|frame interval - {period * 1e3:.2f} ms|, {len(intervals)} intervals): "
          f"p50 {percentile(intervals, 0.5) * 1e3:.2f} ms, p99 {percentile(intervals, 0.99) * 1e3:.2f} ms, "
          f"max {max(intervals, default=float('nan')) * 1e3:.1f} ms")
    print(f"pacing of the simulation thread (/api/stats p99 per 5 s window, {len(pacing)} windows): "
          f"median {percentile(pacing, 0.5) * 1e3:.3f} ms, worst {max(pacing, default=float('nan')) * 1e3:.3f} ms")
    print(f"set-to-ack ({len(acks)} sets): p50 {percentile(acks, 0.5) * 1e3:.2f} ms, "
          f"p99 {percentile(acks, 0.99) * 1e3:.2f} ms, max {max(acks, default=float('nan')) * 1e3:.1f} ms")
    print(f"/healthz ({len(healthz)} probes, {healthz_failures[0]} failed): p50 {percentile(healthz, 0.5) * 1e3:.2f} ms, "
          f"p99 {percentile(healthz, 0.99) * 1e3:.2f} ms, max {max(healthz, default=float('nan')) * 1e3:.1f} ms")
    if errors:
        print(f"client errors ({len(errors)}): " + "; ".join(errors[:5]))


if __name__ == "__main__":
    main()
