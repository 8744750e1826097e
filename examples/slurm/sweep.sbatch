#!/bin/bash
# One shard of a seabed sweep per array task (docs/sweeps.md).
#   sbatch --array=0-3 sweep.sbatch SWEEP_FILE OUT_DIR 4
# Task K runs shard K+1 of the given count, whatever --array says, so
#   sbatch --array=2 sweep.sbatch SWEEP_FILE OUT_DIR 4
# retries task 2 alone. Submit through submit.sh, which creates logs/ first:
# Slurm opens the --output file before the script runs and does not create
# its folder.
#SBATCH --job-name=seabed-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=logs/%x-%A_%a.log
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: sbatch --array=0-(M-1) sweep.sbatch SWEEP_FILE OUT_DIR M" >&2
  exit 2
fi
# exec: scancel's SIGTERM reaches seabed, which stops at its next control
# period and keeps the rows it has written; the retry resumes from them.
exec "${SEABED:-seabed}" sweep "$1" --shard-count "$3" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$2"
