#!/bin/bash
# Merges the shard folders of sweep-array.sbatch into OUT/all (sweep.csv, sweep.md, report.html).
#   sbatch --dependency=afterok:<array job id> scripts/slurm/sweep-merge.sbatch   (same SWEEP/OUT)
# Exits 1 (tables written anyway) when cells are missing.
#SBATCH --job-name=softbench-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
SWEEP=${SWEEP:-mismatch}
OUT=${OUT:-results/$SWEEP}
SOFTBENCH=${SOFTBENCH:-./build/bench/softbench}
exec "$SOFTBENCH" merge "$OUT/all" "$OUT"/shard-*
