#!/bin/bash
# A suite spread over a job array: every task runs its shard of the episodes (episode k in shard
# (k mod N) + 1) into ONE shared folder (each episode folder appears atomically), and a final job
# after the array (`--resume`: it finds every episode finished and runs none) writes the whole
# table, the gates and report.html:
#   SUITE=paper OUT=results/paper jid=$(sbatch --parsable --array=1-8 scripts/slurm/suite-array.sbatch)
#   SUITE=paper OUT=results/paper sbatch --dependency=afterok:$jid --export=ALL,FINAL=1 scripts/slurm/suite-array.sbatch
# A shard exits 0 once its episodes ran, whatever their gates; the final job exits 1 when a gate
# fails, 2 when a finished episode ran with other settings. Extra options: SUITE_ARGS.
#SBATCH --job-name=softbench-suite
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
SUITE=${SUITE:-paper}
OUT=${OUT:-results/$SUITE}
SOFTBENCH=${SOFTBENCH:-./build/bench/softbench}
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
# shellcheck disable=SC2086  # SUITE_ARGS is a list of options
if [ "${FINAL:-0}" = 1 ]; then
  exec "$SOFTBENCH" suite "$SUITE" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume ${SUITE_ARGS:-}
fi
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=1-N}" "${SLURM_ARRAY_TASK_COUNT:?}"
exec "$SOFTBENCH" suite "$SUITE" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-2}" --resume \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" ${SUITE_ARGS:-}
