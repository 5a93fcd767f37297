#!/usr/bin/env bash
# Mutation testing of the core files (not in CI: minutes to hours per file).
#
#   scripts/mutants.sh [GROUP|FILE…] [-- EXTRA cargo-mutants ARGS]
#
# A GROUP names the core files of issue 30; a FILE is a path from the
# repository root (crates/dds/src/…, crates/sim/src/…, src/…). With no
# argument: every group, one after the other (hours on 2 cores).
#
#   dds-core   crates/dds/src: learn/aggregate, learn/state, learn/scale,
#              learn/kernel/**, plan/**, structure/explain, structure/commute,
#              domain, encoding (and the first eight: diffeo, structure,
#              learn/estimator, learn/estimator_u8, flow, predict, popcode,
#              tuples)
#   sim        crates/sim/src/**
#   cli-core   src/config/** (the config rules), src/reallog/**,
#              src/odometry.rs, src/experiment/outdir/**
#
# Which tests judge a mutant: a dds file, the dds crate's lib tests
# (`cargo test -p dds --lib`, seconds a mutant); a sim file, the sim
# crate's tests and the root crate's lib tests; a file of src/, the root
# crate's lib tests and the integration tests that exercise it (TESTS
# below, release-free: the test profile). Doc-tests are not run (each
# would be a separate compile). Set WITH_INTEGRATION=1 to judge dds and sim
# files by the root crate's lib and integration tests too (plan/** and
# structure/explain are exercised end to end there).
#
# cargo-mutants copies the tree to a temporary directory where ../shared is
# not beside it: DIFFEOLAB_DATA is set to the absolute path of the real
# logs so the data tests still run there (never skipped in silence: CI is
# set, so a missing log fails the mutant's tests, which counts as caught,
# and shows in mutants.out/ as every mutant caught — look at the log).
#
# Results land in mutants.out/ (outcomes.json, caught.txt, missed.txt,
# unviable.txt; ignored by git); `-- --iterate` retests only what was
# missed last time, `-- --shard 0/4 --sharding round-robin` a quarter.
#
# Score = caught / (caught + missed), unviable mutants excluded (timeouts
# count as caught). Needs: cargo install cargo-mutants --locked
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
export DIFFEOLAB_DATA="${DIFFEOLAB_DATA:-$(cd "$root/.." && pwd)/shared/data}"
export CARGO_PROFILE_DEV_DEBUG=0 CARGO_PROFILE_DEV_OPT_LEVEL=0

group_files() {
  case "$1" in
    dds-core)
      for f in learn/aggregate.rs learn/state.rs learn/scale.rs learn/kernel \
        plan structure/explain.rs structure/commute.rs domain.rs encoding.rs \
        diffeo.rs structure.rs learn/estimator.rs learn/estimator_u8.rs \
        flow.rs predict.rs popcode.rs tuples.rs; do
        echo "crates/dds/src/$f"
      done
      ;;
    sim) echo crates/sim/src ;;
    cli-core) printf '%s\n' src/config src/reallog src/odometry.rs src/experiment/outdir ;;
    *) return 1 ;;
  esac
}

# The integration tests that exercise the files of src/.
TESTS=(--test cli --test hostile --test output_safety --test readers --test shards)

targets=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  if g=$(group_files "$1"); then
    while read -r f; do targets+=("$f"); done <<<"$g"
  else
    targets+=("$1")
  fi
  shift
done
[ "${1:-}" = "--" ] && shift
if [ ${#targets[@]} -eq 0 ]; then
  for g in dds-core sim cli-core; do
    while read -r f; do targets+=("$f"); done < <(group_files "$g")
  done
fi

# One cargo-mutants run per crate: its files, its tests.
run() {
  local pkg=$1
  shift
  local files=() f
  for f in "${targets[@]}"; do
    case "$f" in
      crates/dds/*) [ "$pkg" = dds ] || continue ;;
      crates/sim/*) [ "$pkg" = sim ] || continue ;;
      *) [ "$pkg" = diffeolab ] || continue ;;
    esac
    if [ -d "$f" ]; then
      files+=(-f "$f/**/*.rs" -f "$f/*.rs")
    else
      files+=(-f "$f")
    fi
  done
  [ ${#files[@]} -gt 0 ] || return 0
  local tests=()
  case "$pkg:${WITH_INTEGRATION:-0}" in
    dds:0) tests=(--test-package dds -- --lib) ;;
    sim:0) tests=(--test-package sim --test-package diffeolab -- --lib) ;;
    *) tests=(--test-package "$pkg" --test-package diffeolab -- --lib "${TESTS[@]}") ;;
  esac
  CI=true cargo mutants -p "$pkg" "${files[@]}" -j 1 --timeout 120 \
    --output "mutants.out.$pkg" "$@" "${tests[@]}"
}

status=0
for pkg in dds sim diffeolab; do
  run "$pkg" "$@" || status=$?
done

# the score per file
python3 - <<'PY'
import glob, json, collections
s = collections.defaultdict(collections.Counter)
for path in glob.glob("mutants.out.*/mutants.out/outcomes.json"):
    for x in json.load(open(path))["outcomes"]:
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
exit $status
