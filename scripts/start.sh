#!/usr/bin/env bash
# Quick start 1: set up, build and run the main job: `seabed serve` on the
# default scenario (table_contact), the viewer at http://127.0.0.1:8080/.
# Arguments go to `seabed serve` (e.g. --port 9000, a scenario file, --loop).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/bootstrap.sh"
"$root/scripts/build.sh"
exec "$root/build/app/seabed" serve "$@"
