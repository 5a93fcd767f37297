#!/usr/bin/env python3
"""Learn a model from your own data with `diffeolab fit`, then read it back.

Builds frames of a random scene on a 24 x 32 torus moved by a known shift per
command (including "stay"), writes frames.npy and commands.csv, runs
`diffeolab fit`, loads model.npz with plain NumPy and checks that the learned
pull-back map of each command is its shift on at least 99 % of the cells and
that "stay" is the null command. NumPy only.

    python3 examples/python/fit_shifts.py [--diffeolab PATH] [--out DIR]
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

SHIFTS = {(0.0, 0.0): (0, 0), (1.0, 0.0): (0, 2), (0.0, 1.0): (1, 0), (-1.0, 0.0): (0, -2)}


def make_data(rng, t=600, h=24, w=32, hold=6):
    y = rng.random((h, w), dtype=np.float32)
    cmds = list(SHIFTS)
    frames, rows = [], []
    for k in range(t):
        frames.append(y.copy())
        u = cmds[(k // hold) % len(cmds)]
        rows.append(u)
        dr, dc = SHIFTS[u]
        # pull-back: y1[i] = y0[i + (dr, dc)]
        y = np.roll(y, shift=(-dr, -dc), axis=(0, 1))
        y = 0.95 * y + 0.05 * rng.random((h, w), dtype=np.float32)
    return np.stack(frames).astype(np.float32), rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--diffeolab", default="diffeolab", help="the diffeolab binary")
    ap.add_argument("--out", default=None, help="working directory [default: a temporary one]")
    args = ap.parse_args()
    work = pathlib.Path(args.out or tempfile.mkdtemp(prefix="fit-shifts-"))
    work.mkdir(parents=True, exist_ok=True)
    frames, rows = make_data(np.random.default_rng(7))
    np.save(work / "frames.npy", frames)
    with open(work / "commands.csv", "w") as f:
        f.write("v,w\n")
        for u in rows:
            f.write(f"{u[0]},{u[1]}\n")
    out = work / "fit"
    subprocess.run(
        [args.diffeolab, "fit", "--frames", str(work / "frames.npy"),
         "--commands", str(work / "commands.csv"), "--wrap", "both",
         "--search-radius", "3,3", "--out", str(out)],
        check=True,
    )
    z = np.load(out / "model.npz")  # allow_pickle=False: plain arrays only
    h, w = (int(v) for v in z["domain_shape"])
    rr, cc = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    ok = True
    for j, u in enumerate(tuple(float(x) for x in c) for c in z["commands"]):
        dr, dc = SHIFTS[u]
        want = np.stack([(rr + dr) % h, (cc + dc) % w], axis=-1)
        frac = np.mean(np.all(z["phi"][j] == want, axis=-1))
        print(f"command {u}: shift ({dr}, {dc}) on {100 * frac:.1f} % of cells; "
              f"mean flow {z['flow'][j].reshape(-1, 2).mean(axis=0).round(2)}")
        ok &= frac >= 0.99
    summary = json.loads((out / "summary.json").read_text())
    print("null commands:", summary["null_commands"])
    ok &= summary["null_commands"] == [[0, 0]]
    meta = json.loads(str(z["meta"][0]))
    print("format:", meta["format"], "version", int(z["format_version"][0]))
    if not ok:
        sys.exit("the learned maps are not the shifts")


if __name__ == "__main__":
    main()
