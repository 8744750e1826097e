#!/usr/bin/env bash
# The fuzz targets of fuzz/ (docs/fuzzing.md): builds them (in build-fuzz,
# configured here with clang-14 and -DSEABED_FUZZ=ON, or in a folder already
# configured so, as CI's sanitizer build is), makes each target's seed corpus
# in fuzz/corpus/TARGET/ from the repository's own files, and runs every
# target for SECONDS each, SEABED_FUZZ_PARALLEL at a time. Exits 1 when a
# target crashes, leaks, times out or runs out of memory, naming the
# reproducer (fuzz/artifacts/TARGET/...), and 2 on a bad argument. What a run
# finds stays in the corpus folder for the next run (both folders are ignored
# by git).
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
# Environment: SEABED_FUZZ_BUILD_DIR (default build-fuzz), SEABED_FUZZ_TARGETS
# (a space-separated subset, e.g. "fuzz_http_path"), SEABED_FUZZ_PARALLEL
# (targets run at once, default 1), SEABED_FUZZ_JOBS (build jobs, default 2),
# CC/CXX (default clang-14/clang++-14).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
build="${SEABED_FUZZ_BUILD_DIR:-$root/build-fuzz}"
all_targets="fuzz_scenario_loader fuzz_sweep_loader fuzz_set_override fuzz_ws_message fuzz_requests fuzz_http_path"
targets="${SEABED_FUZZ_TARGETS:-$all_targets}"
for t in $targets; do
  case " $all_targets " in
    *" $t "*) ;;
    *) echo "fuzz.sh: SEABED_FUZZ_TARGETS: unknown target \"$t\" (expected some of: $all_targets)" >&2; exit 2 ;;
  esac
done
case "$seconds" in
  ''|*[!0-9]*|0|0*) echo "fuzz.sh: SECONDS_PER_TARGET: expected a whole number of seconds from 1 up, got \"$seconds\"" >&2; exit 2 ;;
esac
corpus_root="$root/fuzz/corpus"
artifact_root="$root/fuzz/artifacts"
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

# A build folder configured with -DSEABED_FUZZ=ON already (CI's sanitizer
# build, which also holds the tests) keeps its configuration; any other is
# configured here as a fuzz-only build.
if ! grep -qs '^SEABED_FUZZ:BOOL=ON$' "$build/CMakeCache.txt"; then
  CC="${CC:-clang-14}" CXX="${CXX:-clang++-14}" nice cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSEABED_FUZZ=ON -DSEABED_BUILD_TESTS=OFF -DSEABED_BUILD_BENCH=OFF -DSEABED_PYTHON=OFF "${launcher[@]}" > /dev/null
fi
nice cmake --build "$build" -j "${SEABED_FUZZ_JOBS:-2}" --target fuzz_all

# ---- seed corpora, from the repository's files ----
seed() {  # seed TARGET NAME TEXT: one seed file
  printf '%s' "$3" > "$corpus_root/$1/seed-$2"
}
# Every target's seed folder is made, also for targets not run this time (the
# seeds below are written for all of them).
for t in $all_targets; do
  mkdir -p "$corpus_root/$t" "$artifact_root/$t"
done
for f in "$root"/assets/scenarios/*.json "$root"/tests/data/scenarios/*.json "$root"/tests/app/malformed/*.json; do
  [ "$(basename "$f")" = scenario.schema.json ] && continue
  cp "$f" "$corpus_root/fuzz_scenario_loader/seed-$(basename "$(dirname "$f")")-$(basename "$f")"
done
for f in "$root"/assets/sweeps/*.json "$root"/tests/data/sweeps/*.json; do
  cp "$f" "$corpus_root/fuzz_sweep_loader/seed-$(basename "$(dirname "$f")")-$(basename "$f")"
done
n=0
for s in 'control.contact_threshold_N=5' 'control.controller=basic' 'control.controller="extended"' \
         'trajectory.waypoints.1.duration_s=2' 'control.gains.k_q_Nm_per_rad.2=300' \
         'control.gains.k_q_Nm_per_rad=[300,300,300,300]' 'model_errors.gravity_scale=1.1' \
         'model_errors.motor_offset_deg=[1,-1,0.5,0]' 'sensors.seed=3' 'duration_s=1e309' \
         'world.obstacles.0.size_m=[0.1,0.2,0.3]' 'world.obstacles.1={"name":"box","shape":"box","size_m":[0.1,0.1,0.1],"position_m":[0.3,0,0.2]}' \
         'control.detector.kind=joint' 'control.reaction.kind=retreat' 'expect.cartesian_error_final_m.lt=0.01' \
         'trajectory.waypoints.0.position_m.2=0.2' 'name=x=y' '=5' 'control.=1' 'control..x=1'; do
  seed fuzz_set_override "$((n += 1))" "$s"
done
n=0
for s in '{"type": "set", "id": 1, "path": "control.contact_threshold_N", "value": 12}' \
         '{"type": "set", "id": "a", "path": "control.gains.k_q_Nm_per_rad.2", "value": 250}' \
         '{"type": "set", "id": 2, "path": "control.controller", "value": "basic"}' \
         '{"type": "set", "id": 3, "path": "model_errors.motor_offset_deg", "value": [1, 0, 0, 0]}' \
         '{"type": "set", "id": 4, "path": "server.time_scale", "value": 2}' \
         '{"type": "set", "id": 5, "path": "control.detector.kind", "value": "joint"}' \
         '{"type": "command", "id": 6, "name": "pause"}' \
         '{"type": "command", "id": 7, "name": "step", "periods": 10}' \
         '{"type": "command", "id": 8, "name": "load_scenario", "file": "assets/scenarios/pick.json"}' \
         '{"type": "command", "id": 9, "name": "push", "body": "link_3", "force": [0, 0, 10], "point": [0, 0, 0]}' \
         '{"type": "command", "id": 10, "name": "compare", "on": true}' \
         '{"type": "command", "id": 11, "name": "record_start"}' \
         '{"type": "set", "path": "a.b", "value": 1, "path": "c"}' \
         '[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]' \
         '{"type": "set", "id": 1e-320, "path": "x", "value": 1e400}'; do
  seed fuzz_ws_message "$((n += 1))" "$s"
  seed fuzz_requests "$n" "$s"
done
# fuzz_requests: also HTTP bodies (POST /api/params, /api/commands/NAME).
for s in '{"path": "server.stream_hz", "value": 30}' '{"control.contact_threshold_N": 9, "server.time_scale": 0.5}' \
         '{"on": true}' '{"periods": 10001}' '{"body": "link_2", "force": [30, 40, 0]}' ''; do
  seed fuzz_requests "$((n += 1))" "$s"
done
n=0
for s in /viewer/index.html /viewer/main.js /viewer/./main.js /viewer/ /robots/biorob_x5/biorob_x5.urdf \
         /robots/biorob_x5/meshes/link_1.obj /vendor/three/build/three.module.js /vendor/uplot/dist/uPlot.min.css \
         /viewer/../../etc/passwd /robots/../../../etc/passwd /vendor/three/../uplot/LICENSE /viewer/..%2f..%2fetc \
         '/viewer//etc/passwd' '/robots/biorob_x5/..' /viewer/index.html/.. '/api/params' \
         $'GET /viewer/index.html HTTP/1.1\r\nHost: x\r\nContent-Length: 12\r\n\r\n' \
         $'POST /api/params HTTP/1.1\r\nContent-Length: 5\r\ncontent-length: 6\r\n\r\n' \
         $'POST / HTTP/1.1\nContent-Length: 99999999999999999999\n\n' \
         $'POST / HTTP/1.1\r\nContent-Length: 70000\r\n\r\n'; do
  seed fuzz_http_path "$((n += 1))" "$s"
done

# A dictionary of JSON tokens and the scenario schema's keys and values, for the JSON targets.
dict="$corpus_root/json.dict"
python3 - "$root/assets/scenarios/scenario.schema.json" > "$dict" << 'PY'
import json, sys
words = set()
def walk(node):
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "properties" and isinstance(value, dict):
                words.update(value.keys())
            if key == "enum" and isinstance(value, list):
                words.update(v for v in value if isinstance(v, str))
            walk(value)
    elif isinstance(node, list):
        for value in node:
            walk(value)
walk(json.load(open(sys.argv[1])))
words.update(["scenario", "grid", "random", "seed", "count", "ranges", "overrides", "type", "set", "command",
              "id", "path", "value", "name", "periods", "server.time_scale", "server.stream_hz"])
for w in sorted(words):
    print(json.dumps(json.dumps(w)))
for token in ["{", "}", "[", "]", ":", ",", "true", "false", "null", "-0", "1e308", "1e-320", "//", "/*", "*/"]:
    print(json.dumps(token))
PY

# ---- the runs ----
# SEABED_FUZZ_PARALLEL targets at once (default 1; CI runs one per core).
# Each target's exit status goes to its own file, read once all have ended.
parallel="${SEABED_FUZZ_PARALLEL:-1}"
case "$parallel" in
  ''|*[!0-9]*|0|0*) echo "fuzz.sh: SEABED_FUZZ_PARALLEL: expected a whole number from 1 up, got \"$parallel\"" >&2; exit 2 ;;
esac
run_target() {  # run_target TARGET: one libFuzzer run; its exit status into $build/fuzz/TARGET.status
  local t="$1" log="$build/fuzz/$1.log" status=0
  local options=(-max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
                 -artifact_prefix="$artifact_root/$t/")
  [ "$t" != fuzz_http_path ] && options+=(-dict="$dict")
  (cd "$build/fuzz" && nice "./$t" "${options[@]}" "$corpus_root/$t") > "$log" 2>&1 || status=$?
  echo "$status" > "$build/fuzz/$t.status"
}
for t in $targets; do
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
  echo "== $t: $seconds s"
  rm -f "$build/fuzz/$t.status"
  run_target "$t" &
done
wait
failed=()
summary=()
for t in $targets; do
  log="$build/fuzz/$t.log"
  status="$(cat "$build/fuzz/$t.status" 2>/dev/null || echo "no status")"
  final="$(grep -E '^#[0-9]+' "$log" | tail -1 || true)"
  execs="$(grep -E '^stat::average_exec_per_sec' "$log" | awk '{print $2}' || true)"
  summary+=("$t: $final (average exec/s ${execs:-?})")
  if [ "$status" != 0 ]; then
    failed+=("$t")
    echo "!! $t failed (exit $status); log $log"
    grep -E 'ERROR: |SUMMARY: |Test unit written to|==[0-9]+==' "$log" | head -20 || true
    for reproducer in $(grep -o 'Test unit written to .*' "$log" | awk '{print $5}'); do
      echo "!! reproducer: $reproducer   (rerun: $build/fuzz/$t $reproducer)"
    done
  fi
done
echo "== summary ($seconds s per target)"
printf '%s\n' "${summary[@]}"
if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]}"
  exit 1
fi
echo "fuzz: no crash"
