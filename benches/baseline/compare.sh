#!/usr/bin/env bash
# Run the Rust learner (`diffeolab bench learn`) and the NumPy baseline
# (benches/baseline/learn_numpy.py) on the same sizes, one after the other,
# and print the frames-per-second ratio (best of 5 repetitions on each side,
# so that the other tenants of a shared machine disturb both alike).
# Installs NumPy with pip if missing.
#
# usage: benches/baseline/compare.sh [SIZE...]   (SIZE = HxWxK or HxWxKxu8,
#        default 100x100x31 100x100x15 100x100x31xu8 100x100x15xu8; the u8
#        sizes feed 8-bit frames to both: the exact 8-bit learner, and NumPy
#        converting them to float32)
set -euo pipefail
cd "$(dirname "$0")/../.."
python3 -c "import numpy" 2>/dev/null || python3 -m pip install --quiet numpy
cargo build --release --quiet
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100x100x31 100x100x15 100x100x31xu8 100x100x15xu8)
for s in "${sizes[@]}"; do
  IFS=x read -r h w k u <<<"$s"
  flag=()
  scale=1
  if [ "${u:-}" = u8 ]; then flag=(--u8); scale=4; fi
  # frames sized so each side runs for a second or more
  rust=$(./target/release/diffeolab bench learn --height "$h" --width "$w" --window "$k" --frames $((scale * 10000000000 / (h * w * k * k) + 64)) --repeat 5 "${flag[@]}")
  numpy=$(python3 benches/baseline/learn_numpy.py --height "$h" --width "$w" --window "$k" --frames $((300000000 / (h * w * k * k) + 8)) --repeat 5 "${flag[@]}")
  echo "$rust"
  echo "$numpy"
  fr=$(sed -n 's/.*frames_per_s=\([0-9.]*\).*/\1/p' <<<"$rust")
  fn=$(sed -n 's/.*frames_per_s=\([0-9.]*\).*/\1/p' <<<"$numpy")
  python3 -c "print(f'ratio {\"$s\"}: rust/numpy frames_per_s = {$fr / $fn:.1f}x')"
done
