#!/usr/bin/env bash
# Mutation testing of the learner library (not in CI: minutes per module).
#
#   scripts/mutants.sh [FILE…] [-- EXTRA cargo-mutants ARGS]
#
# FILEs are paths under crates/dds/src (default: the core modules). Each
# mutant is built and checked with the dds crate's lib tests only
# (`cargo test -p dds --lib`): they need no data beside the checkout, which
# matters because cargo-mutants copies the tree to a temporary directory
# where ../shared is not beside it. Doc-tests are not run (each would be a
# separate compile). Unoptimised builds without debug info keep a mutant at
# about 5 s on 2 cores. Results land in mutants.out/ (outcomes.json,
# caught.txt, missed.txt, unviable.txt); `-- --iterate` retests only what was
# missed last time, `-- --shard 0/4 --sharding round-robin` a quarter.
#
# Score = caught / (caught + missed), unviable mutants excluded (timeouts
# count as caught). Needs: cargo install cargo-mutants --locked
set -euo pipefail
cd "$(dirname "$0")/.."
files=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  files+=("$1")
  shift
done
[ "${1:-}" = "--" ] && shift
if [ ${#files[@]} -eq 0 ]; then
  files=(diffeo.rs structure.rs learn/estimator.rs learn/estimator_u8.rs flow.rs predict.rs popcode.rs tuples.rs)
fi
args=()
for f in "${files[@]}"; do
  args+=(-f "crates/dds/src/${f#crates/dds/src/}")
done
export CARGO_PROFILE_DEV_DEBUG=0 CARGO_PROFILE_DEV_OPT_LEVEL=0
cargo mutants -p dds "${args[@]}" -j 1 --timeout 60 "$@" -- --lib
# the score per file
python3 - <<'PY'
import json, collections
o = json.load(open("mutants.out/outcomes.json"))["outcomes"]
s = collections.defaultdict(collections.Counter)
for x in o:
    m = x.get("scenario", {})
    if not isinstance(m, dict) or "Mutant" not in m:
        continue
    s[m["Mutant"]["file"]][x["summary"]] += 1
for f, c in sorted(s.items()):
    caught = c["CaughtMutant"] + c["Timeout"]
    missed = c["MissedMutant"]
    tot = caught + missed
    print(f"{f}: {caught}/{tot} caught ({100 * caught / max(tot, 1):.1f} %), {c['Unviable']} unviable")
PY
