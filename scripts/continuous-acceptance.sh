#!/usr/bin/env bash
# Issue 26's acceptance for simulated continuous runs, re-runnable:
# 20-minute continuous unicycle and car-like runs at seeds nobody tuned on
# (default 101-110), each judged on
#   - one-step held-out error <= 0.8 x the 3x3 sign model's
#     (summary.json discrete_comparison.ratio), and
#   - the null and reversible directions right (matches_expected).
# Prints a Markdown table and the pass count per robot (>= 9/10 asked).
#
# Usage: scripts/continuous-acceptance.sh [FIRST_SEED [LAST_SEED]]
#   BIN=path/to/diffeolab (default target/release/diffeolab)
#   OUT=dir for the runs (default a fresh temporary directory)
set -euo pipefail
cd "$(dirname "$0")/.."
first=${1:-101}
last=${2:-110}
bin=${BIN:-target/release/diffeolab}
out=${OUT:-$(mktemp -d)}
[ -x "$bin" ] || { echo "error: $bin not found: cargo build --release first" >&2; exit 2; }
for robot in unicycle car-like; do
  for seed in $(seq "$first" "$last"); do
    dir="$out/$robot-$seed"
    rm -rf "$dir"
    "$bin" run "experiments/continuous-$robot.toml" --seed "$seed" --out "$dir" --quiet >/dev/null
  done
done
python3 - "$out" "$first" "$last" <<'PY'
import json, sys
out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
print("| robot | seed | error ÷ sign model's (≤ 0.8) | null | reversible | matches_expected | pass |")
print("|---|---:|---:|---|---|---|---|")
passes = {}
for robot in ["unicycle", "car-like"]:
    for seed in range(first, last + 1):
        s = json.load(open(f"{out}/{robot}-{seed}/summary.json"))
        r = s["discrete_comparison"]["ratio"]
        ok = r is not None and r <= 0.8 and s["matches_expected"]
        passes.setdefault(robot, [0, 0])
        passes[robot][0] += ok
        passes[robot][1] += 1
        rev = len(s["reversible_directions"])
        rs = "n/a" if r is None else f"{r:.3f}"
        print(f"| {robot} | {seed} | {rs} | {s['null_directions']} | {rev} pairs | "
              f"{s['matches_expected']} | {'yes' if ok else 'NO'} |")
for robot, (k, n) in passes.items():
    print(f"{robot}: {k}/{n} pass (≥ {int(0.9 * n + 0.999)}/{n} asked)")
PY
