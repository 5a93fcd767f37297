#!/bin/bash
# Submit an experiment in N shards to Slurm: a job array (simulate + learn
# --state per shard) and a merge job that starts when every shard succeeded.
#
#   scripts/slurm/submit.sh EXPERIMENT N WORK [sbatch flags...]
#
# DIFFEOLAB (the binary), SEED and EXTRA pass through to the jobs. Prints
# the merge job's id; the result is WORK/merged/ (model.npz, tables,
# summary.json, report.md, state.npz).
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 EXPERIMENT N WORK [sbatch flags...]" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
EXPERIMENT=$(realpath "$1"); N=$2; WORK=$(realpath -m "$3"); shift 3
DIFFEOLAB=$(command -v "${DIFFEOLAB:-diffeolab}" || true)
[ -n "$DIFFEOLAB" ] || { echo "set DIFFEOLAB to the diffeolab binary" >&2; exit 2; }
mkdir -p "$WORK"
export DIFFEOLAB EXPERIMENT WORK SHARDS=$N
array=$(sbatch --parsable --chdir="$WORK" --array=0-$((N - 1)) --export=ALL "$@" "$here/shard.sbatch")
sbatch --parsable --chdir="$WORK" --dependency=afterok:"${array%%;*}" --export=ALL "$@" "$here/merge.sbatch"
