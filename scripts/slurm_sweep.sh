#!/bin/bash
# Submit a sweep as a SLURM job array of N shards, then a job that merges them.
#
#   scripts/slurm_sweep.sh configs/fig3.yaml 16 results/fig3
#
# writes results/fig3.shard-I-of-16.h5 (one per task) and, once every task has
# ended, results/fig3.h5.  Extra sbatch options go in SBATCH_* variables, e.g.
# SBATCH_PARTITION=short SBATCH_ACCOUNT=myproject scripts/slurm_sweep.sh ...
set -euo pipefail
SPEC=${1:?usage: slurm_sweep.sh SPEC N OUTPUT_PREFIX}
N=${2:?usage: slurm_sweep.sh SPEC N OUTPUT_PREFIX}
PREFIX=${3:?usage: slurm_sweep.sh SPEC N OUTPUT_PREFIX}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$(dirname "$PREFIX")"
ARRAY=$(sbatch --parsable --array="0-$((N - 1))" "$HERE/slurm_array.sh" "$SPEC" "$PREFIX")
PARTS=()
for ((i = 0; i < N; i++)); do PARTS+=("$PREFIX.shard-$i-of-$N.h5"); done
MERGE=$(sbatch --parsable --dependency="afterany:$ARRAY" --job-name=rollsweep-merge \
        --output="rollsweep-merge-%j.out" --wrap "rollsweep merge $PREFIX.h5 ${PARTS[*]}")
echo "array job $ARRAY ($N shards), merge job $MERGE -> $PREFIX.h5"
