#!/usr/bin/env bash
# Regenerate the reference outputs in results/ from the shipped experiments.
# Everything but the "Timings" section of each report.md is reproducible
# byte for byte from the seeds in the experiment files.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
for e in all camera camera-2d dynamic-unicycle field-sampler real-mit-csail real-mit-csail-rosbag2 real-breezyslam; do
  ./target/release/diffeolab run "experiments/$e.toml" --quiet
done
for s in invariance-unicycle invariance-car-like invariance-unicycle-uniform-code; do
  ./target/release/diffeolab sweep "experiments/$s.toml" --quiet
done
for e in plan-unicycle plan-car-like; do
  ./target/release/diffeolab plan "experiments/$e.toml" --quiet
done
# The robustness map (issue 17): robot speed × sensor noise, and robot speed
# × sensor presets, seeds 1-10; each axis value replaces a whole table.
robot() { echo "{kind=\"unicycle\",radius=0.2,dt=0.05,max_linear=$1,max_angular=$2}"; }
speeds="$(robot 0.3 0.4),$(robot 0.5 0.6),$(robot 1.0 1.2)"
sensor() { echo "{kind=\"range-finder\",preset=\"$1\",rate_hz=10.0}"; }
presets="$(sensor 360),$(sensor cheap-360),$(sensor sick-lms200),$(sensor hokuyo-urg-04lx)"
./target/release/diffeolab curve experiments/robustness-unicycle.toml --quiet --seeds 1-10 \
  --axis "scenario.robot=$speeds" --axis scenario.sensor.noise_std=0.01,0.03,0.05,0.08 \
  --out results/curve-robustness-unicycle
./target/release/diffeolab curve experiments/robustness-unicycle.toml --quiet --seeds 1-10 \
  --axis "scenario.robot=$speeds" --axis "scenario.sensor=$presets" \
  --out results/curve-robustness-unicycle-presets
