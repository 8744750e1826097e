#!/usr/bin/env bash
# The main job, briefly: starts `seabed serve` on the default scenario on free
# ports, waits for /healthz to answer with the simulation advancing, fetches
# the viewer page and /api/info, then stops it with SIGINT and expects exit 0.
# Used by .ci/run. Usage: scripts/smoke_serve.sh [path/to/seabed]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seabed="${1:-$root/build/app/seabed}"
log="$(mktemp)"
"$seabed" serve --port 0 > "$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2> /dev/null || true; rm -f "$log"' EXIT
url=""
for _ in $(seq 100); do
  url="$(grep -o 'http://127.0.0.1:[0-9]*/' "$log" | head -1 || true)"
  [ -n "$url" ] && break
  sleep 0.1
done
[ -n "$url" ] || { echo "smoke: seabed serve printed no URL"; cat "$log"; exit 1; }
python3 - "$url" << 'PY'
import json, sys, time, urllib.request
url = sys.argv[1]
def get(path):
    with urllib.request.urlopen(url + path, timeout=5) as r:
        return r.status, r.read()
t0 = json.loads(get("healthz")[1])["sim_time_s"]
time.sleep(1.0)
t1 = json.loads(get("healthz")[1])["sim_time_s"]
assert t1 > t0 + 0.3, f"simulation time did not advance in real time: {t0} -> {t1}"
status, page = get("")
assert status == 200 and (b"<canvas" in page or b"importmap" in page), "viewer page missing"
info = json.loads(get("api/info")[1])
assert info["websocket_url"].startswith("ws://"), info
print(f"smoke: {url} serves the viewer, sim time {t0:.2f} -> {t1:.2f} s in 1 s wall, WebSocket {info['websocket_url']}")
PY
kill -INT "$pid"
code=0
wait "$pid" || code=$?
trap 'rm -f "$log"' EXIT
[ "$code" -eq 0 ] || { echo "smoke: seabed serve exited $code after SIGINT"; cat "$log"; exit 1; }
echo "smoke: seabed serve stopped cleanly on SIGINT"
