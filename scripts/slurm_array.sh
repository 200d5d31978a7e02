#!/bin/bash
# One shard of a sweep per task of a SLURM job array; each writes its own archive.
#
#   sbatch --array=0-15 scripts/slurm_array.sh configs/fig3.yaml
#
# or let scripts/slurm_sweep.sh submit the array and the merge after it.  A task
# killed at its wall time (SLURM sends SIGTERM first) commits what it finished;
# resubmitting the same array resumes every shard where it stopped.
#SBATCH --job-name=rollsweep
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --signal=TERM@60
#SBATCH --output=rollsweep-%A_%a.out
set -euo pipefail
SPEC=${1:?usage: sbatch --array=0-(N-1) slurm_array.sh SPEC [OUTPUT_PREFIX]}
PREFIX=${2:-}
INDEX=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=0-(N-1) ...}
# tasks are numbered from 0: the count is the highest index + 1
COUNT=${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:?} + 1 ))}
ARGS=(--shard "$INDEX/$COUNT" -j "${SLURM_CPUS_PER_TASK:-1}" --no-progress)
if [ -n "$PREFIX" ]; then
    ARGS+=(-o "$PREFIX.shard-$INDEX-of-$COUNT.h5")
fi
# exit code 1 (some case failed) is recorded in the archive; do not fail the task for it
rollsweep run "$SPEC" "${ARGS[@]}" || [ $? -eq 1 ]
