#!/usr/bin/env bash
# The Debian package, built and tried as a lab machine would (docs/install.md):
# cpack writes BUILD/seabed_<version>_<arch>.deb; apt-get installs it; then,
# from an empty folder and without the source tree's help,
#   - seabed run /usr/share/seabed/scenarios/pick.json passes and writes its files,
#   - seabed serve answers /healthz and serves the viewer and its vendored files,
#   - Debian's python3 imports seabed from dist-packages and runs a session;
# and apt-get removes it again. Prints the package's size. Needs root.
#   scripts/deb_check.sh [BUILD_DIR]   (default ./build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath "${1:-$root/build}")
(cd "$build" && cpack -G DEB >/dev/null)
deb=$(ls -t "$build"/seabed_*.deb | head -n 1)
echo "deb_check: $(basename "$deb"): $(du -h "$deb" | cut -f1) ($(stat -c %s "$deb") bytes), $(dpkg-deb -c "$deb" | wc -l) entries"
echo "deb_check: depends on: $(dpkg-deb -f "$deb" Depends)"
if dpkg-query -W -f='${Status}' seabed 2>/dev/null | grep -q "install ok installed"; then
  echo "deb_check: seabed is installed already; refusing to replace it" >&2
  exit 2
fi
DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "$deb" >/dev/null
work=$(mktemp -d /tmp/seabed-deb.XXXXXX)
server=""
cleanup() {
  [ -n "$server" ] && kill "$server" 2>/dev/null && wait "$server" 2>/dev/null || true
  DEBIAN_FRONTEND=noninteractive apt-get remove -y -q seabed >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
cd "$work"
[ "$(command -v seabed)" = /usr/bin/seabed ] || { echo "deb_check: seabed is not /usr/bin/seabed" >&2; exit 1; }
seabed --version | grep -q "data folder: /usr/share/seabed" ||
  { echo "deb_check: the installed seabed does not use /usr/share/seabed: $(seabed --version)" >&2; exit 1; }
seabed run /usr/share/seabed/scenarios/pick.json --out run > run.txt ||
  { echo "deb_check: seabed run failed:" >&2; cat run.txt >&2; exit 1; }
for f in metrics.json timeseries.csv junit.xml report.html; do
  [ -s "run/$f" ] || { echo "deb_check: run/$f missing" >&2; exit 1; }
done
echo "deb_check: seabed run: $(grep -o 'verdict  *[A-Z]*' run.txt | head -n 1)"

port=$((20000 + RANDOM % 20000))
seabed serve --port "$port" > serve.txt 2>&1 &
server=$!
/usr/bin/python3 - "$port" <<'PY'
import sys, time, urllib.request
port = sys.argv[1]
def get(path):
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=5) as r:
        return r.status, r.read()
for _ in range(100):
    try:
        status, body = get("/healthz")
        break
    except OSError:
        time.sleep(0.1)
else:
    sys.exit("deb_check: /healthz never answered")
assert status == 200, status
status, page = get("/")
assert status == 200 and b"<html" in page.lower(), page[:200]
for path in ["/vendor/three/build/three.module.js", "/vendor/urdf-loader/src/URDFLoader.js",
             "/vendor/lil-gui/dist/lil-gui.esm.min.js", "/vendor/uplot/dist/uPlot.iife.min.js",
             "/robots/biorob_x5/biorob_x5.urdf"]:
    status, body = get(path)
    assert status == 200 and len(body) > 100, (path, status)
print("deb_check: seabed serve: /healthz, the viewer and its vendored files answer")
PY
kill "$server"; wait "$server" 2>/dev/null || true; server=""

env -u PYTHONPATH /usr/bin/python3 - <<'PY'
import seabed
assert seabed.__file__.startswith("/usr/lib/python3/dist-packages/seabed/"), seabed.__file__
m = seabed.Session("/usr/share/seabed/scenarios/pick.json", set={"duration_s": 0.5}).run()
assert m["incomplete"] is False
print(f"deb_check: python3 imports {seabed.__file__} and runs a session")
PY
DEBIAN_FRONTEND=noninteractive apt-get remove -y -q seabed >/dev/null
[ ! -e /usr/bin/seabed ] && [ ! -e /usr/share/seabed/assets ] || { echo "deb_check: files left after removal" >&2; exit 1; }
echo "deb_check: removed; PASS"
