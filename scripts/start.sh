#!/usr/bin/env bash
# Quick start 1: set up, build and run the main job.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/bootstrap.sh"
"$root/scripts/build.sh"
exec "$root/build/app/seabed" hold "$@"
