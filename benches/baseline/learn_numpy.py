#!/usr/bin/env python3
"""The paper's DDS learner, vectorised the usual NumPy way (Section II-B):
one array operation per window offset over the whole image.

Synthetic frames with a known shift on an H x W torus, like
`diffeolab bench learn`; the recovered map is checked. Prints one line with
frames_per_s=.
"""
import argparse
import sys
import time

import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--height", type=int, default=100)
    p.add_argument("--width", type=int, default=100)
    p.add_argument("--window", type=int, default=15, help="window side (odd)")
    p.add_argument("--frames", type=int, default=50, help="frames per repetition")
    p.add_argument("--repeat", type=int, default=3, help="repetitions; the best is reported")
    p.add_argument("--u8", action="store_true",
                   help="8-bit frames (converted to float32 as they arrive, then the same algorithm)")
    a = p.parse_args()
    if a.window % 2 == 0 or a.window > min(a.height, a.width):
        sys.exit(f"--window {a.window}: must be odd and at most the domain side")
    h, w, r = a.height, a.width, a.window // 2
    shift = (min(r // 2 + 1, r), -max(min(r // 2 + 1, r) - 1, 0))
    rng = np.random.default_rng(11)
    pool = []
    for _ in range(min(a.frames, 16)):
        if a.u8:
            y0 = rng.integers(0, 256, (h, w), dtype=np.uint8)
        else:
            y0 = rng.random((h, w), dtype=np.float32)
        y1 = np.roll(y0, shift, axis=(0, 1))  # content moves by +shift
        pool.append((y0, y1))
    offsets = [(dr, dc) for dr in range(-r, r + 1) for dc in range(-r, r + 1)]
    acc = np.zeros((len(offsets), h, w), dtype=np.float32)
    rates = []
    for _ in range(a.repeat):
        t = time.perf_counter()
        for k in range(a.frames):
            y0, y1 = pool[k % len(pool)]
            if a.u8:
                y0, y1 = y0.astype(np.float32), y1.astype(np.float32)
            # wrap-pad once per frame, then one slice per offset
            y0p = np.pad(y0, r, mode="wrap")
            for o, (dr, dc) in enumerate(offsets):
                acc[o] += np.abs(y1 - y0p[r + dr:r + dr + h, r + dc:r + dc + w])
        rates.append(a.frames / (time.perf_counter() - t))
    best = acc.argmin(axis=0)
    dr = np.array([o[0] for o in offsets])[best]
    dc = np.array([o[1] for o in offsets])[best]
    ok = bool(np.all(dr == -shift[0]) and np.all(dc == -shift[1]))
    rates.sort()
    fps = rates[-1]
    pairs = fps * h * w * len(offsets)
    print(f"numpy learn height={h} width={w} window={a.window} frames={a.frames} "
          f"repeat={a.repeat} images={'u8' if a.u8 else 'f32'} numpy={np.__version__} frames_per_s={fps:.1f} "
          f"frames_per_s_median={rates[len(rates) // 2]:.1f} pairs_per_s={pairs:.3e} "
          f"check={'ok' if ok else 'FAILED'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
