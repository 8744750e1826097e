#!/usr/bin/env bash
# Configures and builds seabed into build/ (or $SEABED_BUILD_DIR). Extra
# arguments go to CMake's configure step, e.g. -DSEABED_SANITIZE=ON.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${SEABED_BUILD_DIR:-$root/build}"
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${SEABED_BUILD_TYPE:-RelWithDebInfo}" "$@" > "$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "$(nproc)"
