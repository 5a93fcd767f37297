#!/usr/bin/env python3
"""Learning speed from Python against the CLI, measured in one run.

The benchmark of issue 28: 100 x 100 frames, a 15 x 15 search window
(radius 7), three commands. Times `diffeolab.fit(frames, commands)` plus
`Model.save` (learning from arrays already in memory) and the CLI's
`diffeolab fit --frames F.npy --commands C.csv` on the same data (which also
reads the files and writes its tables, report and plots), each REPEAT times,
alternating, and prints the best of each and their ratio.

    python3 python/bench_fit.py [--diffeolab target/release/diffeolab] [--frames 200] [--repeat 3]
"""
import argparse
import os
import pathlib
import subprocess
import tempfile
import time

import numpy as np

import diffeolab

REPO = pathlib.Path(__file__).resolve().parents[1]


def data(t, size=100, seed=0):
    rng = np.random.default_rng(seed)
    y = rng.random((size, size)).astype(np.float32)
    shifts = [(0, 0), (0, 2), (1, 0)]
    frames, cmds = [], []
    for k in range(t):
        frames.append(y)
        j = (k // 5) % 3
        cmds.append([float(j), 0.0])
        y = np.roll(y, shifts[j], axis=(0, 1))
    return np.stack(frames), np.array(cmds)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--diffeolab", default=os.environ.get("DIFFEOLAB", str(REPO / "target/release/diffeolab")))
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    frames, cmds = data(a.frames)
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "f.npy", frames)
        np.savetxt(d / "c.csv", cmds, delimiter=",", fmt="%.17g")
        py, cli = [], []
        for i in range(a.repeat):
            t0 = time.perf_counter()
            m = diffeolab.fit(frames, cmds, window=7)
            m.save(d / "py.npz")
            py.append(time.perf_counter() - t0)
            out = d / f"cli{i}"
            t0 = time.perf_counter()
            subprocess.run(
                [a.diffeolab, "fit", "--frames", str(d / "f.npy"), "--commands", str(d / "c.csv"),
                 "--search-radius", "7,7", "--out", str(out)],
                check=True, capture_output=True,
            )
            cli.append(time.perf_counter() - t0)
    print(f"{a.frames} frames of 100x100, 15x15 window, 3 commands, {os.cpu_count()} cores")
    print(f"python diffeolab.fit + save: best {min(py):.3f} s of {a.repeat}")
    print(f"CLI diffeolab fit:           best {min(cli):.3f} s of {a.repeat}")
    print(f"ratio python / CLI: {min(py) / min(cli):.3f}")


if __name__ == "__main__":
    main()
