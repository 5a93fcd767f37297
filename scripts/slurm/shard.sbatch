#!/bin/bash
# One array task per shard: simulate shard I of N, learn it, save its state.
#
#   sbatch --array=0-$((N-1)) --export=ALL,DIFFEOLAB=...,EXPERIMENT=...,WORK=...,SHARDS=N shard.sbatch
#
# Environment (all paths on a file system every node sees):
#   DIFFEOLAB   the diffeolab binary               [default: diffeolab on PATH]
#   EXPERIMENT  the experiment file                (required)
#   WORK        where logs, states and results go  (required)
#   SHARDS      N, the number of shards            [default: the array's size]
#   SEED        a seed instead of the experiment's [optional]
#   EXTRA       more flags for simulate and learn, e.g. "--set learner.images=\"u8\"" [optional]
#   KEEP_LOGS   1 keeps each shard's simulated log [default: removed once learned]
#SBATCH --job-name=diffeolab-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${EXPERIMENT:?set EXPERIMENT to the experiment file}"
: "${WORK:?set WORK to a shared directory}"
DIFFEOLAB=${DIFFEOLAB:-diffeolab}
I=${SLURM_ARRAY_TASK_ID:?run this as a job array (sbatch --array=0-N-1)}
N=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set SHARDS}}
SEED_FLAG=()
[ -n "${SEED:-}" ] && SEED_FLAG=(--seed "$SEED")
read -r -a EXTRA_FLAGS <<< "${EXTRA:-}"
mkdir -p "$WORK"
log="$WORK/shard-$I-of-$N.jsonl"
"$DIFFEOLAB" simulate "$EXPERIMENT" --shard "$I/$N" --out "$log" --quiet "${SEED_FLAG[@]}" "${EXTRA_FLAGS[@]}"
"$DIFFEOLAB" learn "$EXPERIMENT" --log "$log" --state "$WORK/state-$I-of-$N.npz" \
    --out "$WORK/shard-$I-of-$N" --quiet "${EXTRA_FLAGS[@]}"
[ "${KEEP_LOGS:-0}" = 1 ] || rm -f "$log"
