#!/usr/bin/env bash
# Installs what a fresh Debian 12 machine lacks to build and test seabed:
# Debian's packages (Chromium for the browser tests and Slurm with munge for
# the batch test among them), then the browser packages of web/package.json
# (uPlot, which the build inlines into the HTML reports; three.js, urdf-loader and lil-gui, which seabed serve hands to
# the viewer; playwright-core for the browser tests) with `npm ci` from the
# committed package-lock.json. Idempotent: quick when everything is there.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libbullet-dev libeigen3-dev liburdfdom-dev liburdfdom-tools libassimp-dev
  libcpp-httplib-dev nlohmann-json3-dev libwebsocketpp-dev libasio-dev
  liborocos-kdl-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libspdlog-dev
  libtinyxml-dev python3-jsonschema chromium
  slurm-wlm munge  # the real batch test (scripts/slurm_local.sh)
  python3-dev pybind11-dev python3-numpy python3-pytest  # the Python module and its tests
  clang-14 libfuzzer-14-dev  # the sanitizer build and the fuzz targets (docs/fuzzing.md)
)

# Node.js and npm only if there is no npm yet (a machine may have a newer
# Node.js of its own, whose npm is not a Debian package).
command -v npm > /dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "bootstrap: all system packages present"
fi

# web/node_modules from web/package-lock.json, unless it was installed from
# this very lock: `npm ci` leaves the lock's hash in node_modules, and a
# changed lock, a missing node_modules or an interrupted install installs again.
root="$(cd "$(dirname "$0")/.." && pwd)"
stamp="$root/web/node_modules/.seabed-lock.sha256"
lock_hash="$(sha256sum "$root/web/package-lock.json" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$lock_hash" ]; then
  echo "bootstrap: npm ci in web/ (package-lock.json ${lock_hash:0:12})"
  (cd "$root/web" && npm ci --no-audit --no-fund)
  echo "$lock_hash" > "$stamp"
else
  echo "bootstrap: web/node_modules matches package-lock.json"
fi
