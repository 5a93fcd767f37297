#!/usr/bin/env python3
"""The table of the continuous-command results in docs/sweeps-prediction-planning.md ("Continuous commands"): one row per
results/*continuous*/summary.json (written by scripts/regenerate-results.sh).
Usage: python3 scripts/continuous-table.py [RESULTS_DIR]"""
import json, pathlib, sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results")
rows = []
for p in sorted(root.glob("*continuous*/summary.json")):
    s = json.loads(p.read_text())
    m, d = s["prediction_moving"], s["discrete_comparison"]
    f = lambda x: "–" if x is None else f"{x:.2f}"
    worst = max((q["error"] / q["baseline_error"] for q in s["prediction_by_speed"] if q["samples"] >= 20), default=None)
    rows.append(
        f"| {s['experiment']} | {s['pairs_used_fraction']*100:.1f} % | {f(m['gain'])} | {f(m['reference_gain'])} "
        f"| {f(d['error'] / d['discrete_error'])} | {f(worst)} | {s['null_directions']} | {len(s['reversible_directions'])} "
        f"| {'yes' if s['matches_expected'] else '**no**'} |"
    )
print("| experiment | pairs used | moving gain over \"nothing changes\" | reference's gain | error ÷ sign model's | worst speed quartile ÷ \"nothing changes\" | null directions | reversible pairs | matches expected |")
print("|---|---:|---:|---:|---:|---:|---|---:|---|")
print("\n".join(rows))
