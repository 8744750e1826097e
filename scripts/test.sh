#!/usr/bin/env bash
# Quick start 2: set up, build and run every test. The results also go to
# BUILD/ctest-junit.xml (read by scripts/check_skips.py in CI).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/bootstrap.sh"
"$root/scripts/build.sh" "$@"
build="${SEABED_BUILD_DIR:-$root/build}"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 900 --output-junit "$build/ctest-junit.xml"
