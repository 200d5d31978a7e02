#!/bin/bash
# Submit a sweep as a SLURM job array of N shards, then a job that merges them.
#
#   scripts/slurm_sweep.sh [SBATCH_OPTION=VALUE ...] SPEC N OUTPUT_PREFIX
#   scripts/slurm_sweep.sh configs/fig3.yaml 16 results/fig3
#   scripts/slurm_sweep.sh --cpus-per-task=4 --time=02:00:00 --partition=short --account=proj \
#       configs/fig3.yaml 16 results/fig3
#
# writes OUTPUT_PREFIX.shard-I-of-N.h5 (one per task) and, once every task has
# ended, OUTPUT_PREFIX.h5.  Options before SPEC (in --option=value form) go to
# sbatch for the array and the merge job alike (--cpus-per-task only to the
# array); with none, each task takes one CPU and the partition's defaults, which
# run anywhere.  The merge names any shard whose task did not finish (exit code
# 1); running the same command again resumes the unfinished shards (finished
# ones return at once) and merges again.
set -euo pipefail
ARRAY_OPTS=()
MERGE_OPTS=()
while [ $# -gt 0 ] && [[ "$1" == --* ]]; do
    case "$1" in
        --*=*) ;;
        *) echo "slurm_sweep.sh: give sbatch options as --option=value (got $1)" >&2; exit 2 ;;
    esac
    ARRAY_OPTS+=("$1")
    case "$1" in --cpus-per-task=*|--array=*) ;; *) MERGE_OPTS+=("$1") ;; esac
    shift
done
SPEC=${1:?usage: slurm_sweep.sh [--option=value ...] SPEC N OUTPUT_PREFIX}
N=${2:?usage: slurm_sweep.sh [--option=value ...] SPEC N OUTPUT_PREFIX}
PREFIX=${3:?usage: slurm_sweep.sh [--option=value ...] SPEC N OUTPUT_PREFIX}
[[ "$N" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_sweep.sh: N must be a positive integer (got $N)" >&2; exit 2; }
[ -f "$SPEC" ] || { echo "slurm_sweep.sh: no spec file $SPEC" >&2; exit 2; }
HERE=$(cd "$(dirname "$0")" && pwd)
# the jobs run the rollsweep this command finds (sbatch passes the environment on)
ROLLSWEEP=${ROLLSWEEP:-$(command -v rollsweep || true)}
[ -n "$ROLLSWEEP" ] || { echo "slurm_sweep.sh: no rollsweep on PATH (activate its environment first)" >&2; exit 2; }
export ROLLSWEEP
mkdir -p "$(dirname "$PREFIX")"
LOGS=$(dirname "$PREFIX")
ARRAY=$(sbatch --parsable "${ARRAY_OPTS[@]}" --array="0-$((N - 1))" \
        --output="$LOGS/rollsweep-%A_%a.out" "$HERE/slurm_array.sh" "$SPEC" "$PREFIX" "$N")
PARTS=()
for ((i = 0; i < N; i++)); do PARTS+=("$PREFIX.shard-$i-of-$N.h5"); done
MERGE=$(sbatch --parsable "${MERGE_OPTS[@]}" --dependency="afterany:$ARRAY" --job-name=rollsweep-merge \
        --output="$LOGS/rollsweep-merge-%j.out" --wrap "$ROLLSWEEP merge --overwrite $PREFIX.h5 ${PARTS[*]}")
echo "array job $ARRAY ($N shards), merge job $MERGE -> $PREFIX.h5"
