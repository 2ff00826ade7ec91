#!/bin/bash
# Merge the shard folders of examples/slurm/sweep.sbatch and write the report.
#   sbatch --dependency=afterok:JOBID examples/slurm/merge.sbatch results/e5
#SBATCH --job-name=forage-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
set -euo pipefail
OUT=${1:?results folder prefix}
forage merge "$OUT"-shard-* --out "$OUT"
forage report "$OUT"
