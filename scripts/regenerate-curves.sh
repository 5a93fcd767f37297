#!/usr/bin/env bash
# Regenerate the curves in results/curve-*/: learning curves (issue 15),
# movers curves (issue 16) and the robustness map (issue 17). Each is a
# `diffeolab curve` over seeds 1-10; byte for byte reproducible whatever the
# thread count. Hundreds of runs: about 20-40 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=./target/release/diffeolab
for r in unicycle car-like differential-drive; do
  $bin curve "experiments/$r.toml" --quiet --durations 120,300,1200 --seeds 1-10 \
    --out "results/curve-duration-$r"
done
for r in unicycle car-like; do
  $bin curve "experiments/$r.toml" --quiet --axis scenario.world.movers=0,2,5,10,20 --seeds 1-10 \
    --out "results/curve-movers-$r"
done
# The robustness map (issue 17): robot speed × sensor noise, and robot speed
# × sensor presets, seeds 1-10; each axis value replaces a whole table.
robot() { echo "{kind=\"unicycle\",radius=0.2,dt=0.05,max_linear=$1,max_angular=$2}"; }
speeds="$(robot 0.3 0.4),$(robot 0.5 0.6),$(robot 1.0 1.2)"
sensor() { echo "{kind=\"range-finder\",preset=\"$1\",rate_hz=10.0}"; }
presets="$(sensor 360),$(sensor cheap-360),$(sensor sick-lms200),$(sensor hokuyo-urg-04lx)"
$bin curve experiments/robustness-unicycle.toml --quiet --seeds 1-10 \
  --axis "scenario.robot=$speeds" --axis scenario.sensor.noise_std=0.01,0.03,0.05,0.08 \
  --out results/curve-robustness-unicycle
$bin curve experiments/robustness-unicycle.toml --quiet --seeds 1-10 \
  --axis "scenario.robot=$speeds" --axis "scenario.sensor=$presets" \
  --out results/curve-robustness-unicycle-presets
