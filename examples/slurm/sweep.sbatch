#!/bin/bash
# One shard of a forage sweep per array task.
#   sbatch --array=1-16 examples/slurm/sweep.sbatch scenarios/sweeps/e5-team-size.toml results/e5
# then merge (after every task succeeded):
#   sbatch --dependency=afterok:JOBID examples/slurm/merge.sbatch results/e5
#SBATCH --job-name=forage-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=forage-sweep-%A_%a.log
set -euo pipefail
SWEEP=${1:?sweep file}
OUT=${2:?results folder prefix}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
K=${SLURM_ARRAY_TASK_ID:?run as a job array}   # 1..N: use --array=1-N
# --resume: a requeued or restarted task continues where it stopped.
forage sweep "$SWEEP" --quiet --resume --threads "${SLURM_CPUS_PER_TASK:-2}" \
  --shard "$K/$N" --out "$OUT-shard-$K"
