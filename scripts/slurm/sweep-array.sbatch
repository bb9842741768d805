#!/bin/bash
# One shard of a sweep per array task (cell k runs in shard (k mod N) + 1), one folder per shard;
# merge them afterwards with sweep-merge.sbatch (its table equals an unsharded run's).
#   SWEEP=mismatch OUT=results/mismatch sbatch --array=1-8 scripts/slurm/sweep-array.sbatch
#   sbatch --dependency=afterok:<array job id> scripts/slurm/sweep-merge.sbatch   (same SWEEP/OUT)
# Run from the repository root (or set SOFTBENCH). The array size is the shard count N; a
# requeued task resumes where it stopped (--resume). Extra sweep options: SWEEP_ARGS.
#SBATCH --job-name=softbench-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
SWEEP=${SWEEP:-mismatch}
OUT=${OUT:-results/$SWEEP}
SOFTBENCH=${SOFTBENCH:-./build/bench/softbench}
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=1-N}" "${SLURM_ARRAY_TASK_COUNT:?}"
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
# shellcheck disable=SC2086  # SWEEP_ARGS is a list of options
exec "$SOFTBENCH" sweep "$SWEEP" --jobs "${SLURM_CPUS_PER_TASK:-2}" --resume \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}" ${SWEEP_ARGS:-}
