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
