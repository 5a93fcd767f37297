#!/bin/bash
# Merge the states of every shard into $WORK/merged (run after the array,
# with --dependency=afterok:ARRAY_JOB_ID).
#
# Environment: DIFFEOLAB, WORK, SHARDS as for shard.sbatch.
#SBATCH --job-name=diffeolab-merge
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%j.out
set -euo pipefail
: "${WORK:?set WORK to the directory of the shards}"
: "${SHARDS:?set SHARDS to the number of shards}"
DIFFEOLAB=${DIFFEOLAB:-diffeolab}
states=()
for ((i = 0; i < SHARDS; i++)); do
    states+=("$WORK/state-$i-of-$SHARDS.npz")
done
"$DIFFEOLAB" merge "${states[@]}" --out "$WORK/merged"
