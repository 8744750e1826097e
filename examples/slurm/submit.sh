#!/bin/bash
# Submits a seabed sweep as a Slurm job array of M shards and its merge
# (docs/sweeps.md):
#   examples/slurm/submit.sh SWEEP_FILE OUT_DIR [M]
# The merge runs after every task has ended, however it ended
# (afterany); its completeness check is the judge: it exits 1, listing the
# missing runs and writing nothing, when a task failed or was cancelled.
# Retry such a task alone with `sbatch --array=K sweep.sbatch ...` and merge
# again. SEABED names the seabed executable (default: seabed on PATH).
set -euo pipefail
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  echo "usage: $0 SWEEP_FILE OUT_DIR [SHARDS (default 4)]" >&2
  exit 2
fi
sweep=$1 out=$2 shards=${3:-4}
here=$(cd "$(dirname "$0")" && pwd)
seabed=${SEABED:-seabed}
mkdir -p logs "$out"
array=$(sbatch --parsable --array=0-$((shards - 1)) "$here/sweep.sbatch" "$sweep" "$out" "$shards")
merge=$(sbatch --parsable --dependency=afterany:"$array" --job-name=seabed-merge --output=logs/%x-%j.log \
  --wrap "exec '$seabed' sweep merge '$out/sweep.csv' '$out'/sweep.shard-*-of-$shards.csv")
echo "array $array merge $merge"
