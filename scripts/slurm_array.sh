#!/bin/bash
# One shard of a sweep per task of a SLURM job array; each task writes its own archive.
#
#   sbatch --array=0-15 scripts/slurm_array.sh configs/fig3.yaml results/fig3 16
#
# or let scripts/slurm_sweep.sh submit the array and the merge after it.  Give
# resources on the sbatch command line (--cpus-per-task, --time, --partition,
# --account, --mem): nothing is fixed here, so the defaults (one CPU a task, the
# partition's time limit) run on any partition.  The task runs `rollsweep run`
# with -j set to its CPUs.
#
# Stopping: 60 s before the time limit SLURM signals this shell (--signal=B:TERM@60),
# which passes SIGTERM on to rollsweep; rollsweep stops after the case it is
# solving (or kills its workers at -j > 1) and commits every finished case.  The
# same happens at the limit itself and on `scancel` (SIGTERM, then SIGKILL after
# the cluster's KillWait).  Submitting the same task again resumes its shard.
#SBATCH --job-name=rollsweep
#SBATCH --signal=B:TERM@60
#SBATCH --output=rollsweep-%A_%a.out
set -uo pipefail
SPEC=${1:?usage: sbatch --array=0-(N-1) slurm_array.sh SPEC [OUTPUT_PREFIX [N]]}
PREFIX=${2:-}
INDEX=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=0-(N-1) ...}
# the shard count: given (needed when only some tasks are resubmitted), else the array's size
COUNT=${3:-${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:?} + 1 ))}}
ARGS=(--shard "$INDEX/$COUNT" -j "${SLURM_CPUS_PER_TASK:-1}" --no-progress)
if [ -n "$PREFIX" ]; then
    ARGS+=(-o "$PREFIX.shard-$INDEX-of-$COUNT.h5")
fi
# the rollsweep to run: $ROLLSWEEP (slurm_sweep.sh sets it to the one it was started with), else PATH's
ROLLSWEEP=${ROLLSWEEP:-$(command -v rollsweep || true)}
if [ -z "$ROLLSWEEP" ] || [ ! -x "$ROLLSWEEP" ]; then
    echo "slurm_array.sh: no rollsweep in the job's PATH: activate its environment before sbatch," \
         "or set ROLLSWEEP=/path/to/rollsweep" >&2
    exit 2
fi
# a stop request before rollsweep has started ends the task at once (a resubmission does the work)
child=""
trap 'if [ -n "$child" ]; then kill -TERM "$child" 2>/dev/null; else exit 143; fi' TERM INT
"$ROLLSWEEP" run "$SPEC" "${ARGS[@]}" &
child=$!
wait "$child"
status=$?
while kill -0 "$child" 2>/dev/null; do  # the trap interrupted `wait`: wait for the commit to finish
    wait "$child"
    status=$?
done
# exit code 1 (some case failed) is recorded in the archive; do not fail the task for it
if [ "$status" -eq 1 ]; then exit 0; fi
exit "$status"
