#!/bin/bash
# A real Slurm test of the sharded sweep (docs/sweeps.md), on one node:
# slurmctld, slurmd and munged on localhost, started here without systemd and
# stopped by PID at the end. It submits a sweep with examples/slurm/submit.sh
# as a 4-task array and its afterany merge, cancels one task midway, checks
# that the merge refused the incomplete result, retries the task alone with
# `sbatch --array=K`, merges, and compares against a local unsharded run, wall
# time aside. Prints the timings of each step. Exit 0 on success.
#   scripts/slurm_local.sh [SEABED_BINARY]   (default ./build/app/seabed)
# Installs slurm-wlm and munge from Debian when they are missing (root).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seabed=$(realpath "${1:-$root/build/app/seabed}")
[ -x "$seabed" ] || { echo "slurm_local: no seabed binary at $seabed" >&2; exit 2; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm_local: installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/seabed-slurm.XXXXXX)
pids=()
stop_daemons() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}
finish() {
  local code=$?
  stop_daemons
  if [ "$code" -ne 0 ]; then
    echo "slurm_local: FAILED (exit $code); logs in $work" >&2
    tail -n 20 "$work"/*.log "$work"/logs/*.log 2>/dev/null >&2 || true
  else
    rm -rf "$work"
  fi
}
trap finish EXIT
t0=$(date +%s.%N)
step() { printf "slurm_local: %6.1f s  %s\n" "$(awk -v a="$(date +%s.%N)" -v b="$t0" "BEGIN{print a-b}")" "$*"; }
fail() { echo "slurm_local: $*" >&2; exit 1; }

# --- munge and a one-node cluster --------------------------------------------------
mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/logs"
chmod 0755 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" >/dev/null
chmod 0400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/seed" \
  >"$work/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$socket" ] && break; sleep 0.05; done
[ -S "$socket" ] || fail "munged did not start"

host=$(hostname -s)
# Ports of our own, so that another Slurm on the machine is not disturbed.
ctld_port=$((17000 + RANDOM % 2000)); slurmd_port=$((ctld_port + 1))
cpus=$(nproc)
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=seabedtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=10
MinJobAge=600
SlurmdParameters=config_overrides
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 150); do
  state=$(sinfo -h -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node did not come up (sinfo: '$state')"
step "slurmctld, slurmd and munged up on $host ($cpus CPUs)"

# job_state JOB: the state of a job (or array task JOB_K) without accounting.
job_state() { scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }
job_exit() { scontrol -o show job "$1" 2>/dev/null | sed -n 's/.* ExitCode=\([0-9:]*\).*/\1/p' | head -n 1; }
wait_ended() {  # wait_ended JOB...: until none is pending or running (180 s at most)
  for _ in $(seq 900); do
    local busy=0
    for j in "$@"; do
      case "$(job_state "$j")" in PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|"") busy=1 ;; esac
    done
    [ $busy -eq 0 ] && return 0
    sleep 0.2
  done
  fail "jobs $* did not end"
}

# --- the sweep: 12 runs of pick, 3 per shard ------------------------------------
cd "$work"
cat > sweep.json <<JSON
{
  "scenario": "$root/assets/scenarios/pick.json",
  "overrides": {"duration_s": 30},
  "grid": {"control.contact_threshold_N": [6, 8, 10, 12, 14, 16], "control.controller": ["basic", "extended"]}
}
JSON
export SEABED="$seabed"
read -r _ array _ merge < <("$root/examples/slurm/submit.sh" sweep.json out 4)
step "submitted array $array (4 tasks) and merge $merge (afterany)"

# Cancel task 2 (shard 3/4) once it has recorded its first run.
shard3=out/sweep.shard-3-of-4.csv
for _ in $(seq 1200); do
  [ -f "$shard3" ] && [ "$(wc -l < "$shard3")" -ge 2 ] && break
  sleep 0.1
done
[ "$(wc -l < "$shard3")" -ge 2 ] || fail "task 2 recorded nothing"
[ "$(job_state "${array}_2")" = RUNNING ] || fail "task 2 ended before it could be cancelled ($(job_state "${array}_2"))"
scancel "${array}_2"
step "cancelled task ${array}_2 after $(($(wc -l < "$shard3") - 1)) of its 3 runs"
wait_ended "${array}_0" "${array}_1" "${array}_2" "${array}_3" "$merge"
for k in 0 1 3; do
  [ "$(job_state "${array}_$k")" = COMPLETED ] || fail "task $k: $(job_state "${array}_$k")"
done
[ "$(job_state "${array}_2")" = CANCELLED ] || fail "task 2: $(job_state "${array}_2"), expected CANCELLED"
[ "$(job_state "$merge")" = FAILED ] || fail "merge after the cancel: $(job_state "$merge"), expected FAILED"
[ "$(job_exit "$merge")" = 1:0 ] || fail "merge after the cancel: exit $(job_exit "$merge"), expected 1"
grep -q "incomplete: " logs/seabed-merge-"$merge".log || fail "the merge log does not say incomplete"
[ ! -e out/sweep.csv ] || fail "the incomplete merge wrote out/sweep.csv"
step "tasks 0, 1, 3 COMPLETED, task 2 CANCELLED; merge FAILED (exit 1): $(grep -o 'incomplete: [^;]*' logs/seabed-merge-"$merge".log)"
if "$seabed" sweep status out >status.txt; then fail "status says complete"; fi
sed 's/^/    /' status.txt

# The natural retry: that one task alone.
retry=$(sbatch --parsable --array=2 "$root/examples/slurm/sweep.sbatch" sweep.json out 4)
wait_ended "${retry}_2"
[ "$(job_state "${retry}_2")" = COMPLETED ] || fail "retry: $(job_state "${retry}_2")"
grep -q "shard 3/4: 3 runs; [12] already in" logs/seabed-sweep-"${retry}"_2.log ||
  fail "the retry did not resume shard 3/4: $(head -n 1 logs/seabed-sweep-"${retry}"_2.log)"
step "retry ${retry}_2 (sbatch --array=2) COMPLETED: $(grep -o 'shard 3/4: [^;]*; [0-9]* already in' logs/seabed-sweep-"${retry}"_2.log)"
"$seabed" sweep status out >status.txt || fail "status after the retry: $(cat status.txt)"
merge2=$(sbatch --parsable --job-name=seabed-merge --output=logs/%x-%j.log \
  --wrap "exec '$seabed' sweep merge out/sweep.csv out/sweep.shard-*-of-4.csv")
wait_ended "$merge2"
[ "$(job_state "$merge2")" = COMPLETED ] || fail "merge after the retry: $(job_state "$merge2")"
step "merge $merge2 COMPLETED: $(cat logs/seabed-merge-"$merge2".log | head -n 1)"

# --- against a local unsharded run -------------------------------------------------
"$seabed" sweep sweep.json --jobs "$cpus" --out local >local.txt
step "local unsharded run: $(tail -n 1 local.txt | cut -c1-60)..."
python3 - out/sweep.csv local/sweep.csv <<'PY'
import csv, sys
def rows(path):
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    wall = table[0].index("wall_time_s")
    return [r[:wall] + r[wall + 1:] for r in table]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
if a != b:
    sys.exit(f"slurm_local: the merged CSV differs from the local run ({len(a) - 1} against {len(b) - 1} rows)")
print(f"    {len(a) - 1} rows, every column but wall_time_s equal")
PY
step "merged result equals the local run"
echo "slurm_local: PASS"
