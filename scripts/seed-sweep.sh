#!/usr/bin/env bash
# Rerun the three shipped experiments at seeds 1..N (default 13) and print,
# per run, whether the structure matches and which reversible pairs were
# found. Reproduces the seed table of the README.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-13}
cargo build --release --quiet
out=$(mktemp -d)
for e in unicycle car-like differential-drive; do
  for s in $(seq 1 "$n"); do
    ./target/release/diffeolab run "experiments/$e.toml" --seed "$s" --quiet --out "$out/$e-$s" 2>/dev/null
    python3 - "$out/$e-$s/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{s['experiment']:>20} seed {s['seed']:>3}  matches={s['matches_expected']!s:5}  null={s['null_commands']}  pairs={len(s['reversible_pairs'])} {s['reversible_pairs']}")
PY
  done
done
rm -rf "$out"
