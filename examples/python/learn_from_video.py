#!/usr/bin/env python3
"""Learn a model from your own video with the `diffeolab` Python package.

Give frames as a .npy file ((T, H, W) or (T, N); float32, float64 or uint8)
and the commands as a .npy or .csv file ((T, d), one row per frame, row k
applied between frames k and k + 1). Without files, a seeded "video" of a
scene panned left, right and held still is made here, so the script runs as
it is. Prints the commands found null, redundant and reversible, and saves
model.npz (read it back with `diffeolab.Model.load` or plain `np.load`).

    python3 examples/python/learn_from_video.py [FRAMES.npy COMMANDS.{npy,csv}] [--out model.npz]
"""
import argparse
import pathlib

import numpy as np

import diffeolab


def seeded_video(t=300, h=40, w=60, hold=8, seed=0):
    """A textured scene panned by -2, 0 or +2 columns per frame."""
    rng = np.random.default_rng(seed)
    scene = rng.random((h, w + 4 * t)).astype(np.float32)
    pan = {0: 0, 1: 2, 2: -2}
    x, frames, cmds = 2 * t, [], []
    for k in range(t):
        frames.append(scene[:, x : x + w])
        j = (k // hold) % 3
        cmds.append([float(pan[j])])
        x -= pan[j]  # the view moves right: the image moves left
    return np.stack(frames), np.array(cmds)


def load_commands(path):
    p = pathlib.Path(path)
    if p.suffix == ".npy":
        return np.load(p)
    return np.loadtxt(p, delimiter=",", ndmin=2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frames", nargs="?")
    ap.add_argument("commands", nargs="?")
    ap.add_argument("--out", default="model.npz")
    ap.add_argument("--window", type=int, default=4, help="search radius, cells")
    a = ap.parse_args()
    if a.frames:
        frames, commands = np.load(a.frames), load_commands(a.commands)
    else:
        frames, commands = seeded_video()
    model = diffeolab.fit(frames, commands, window=a.window)
    s = model.structure()
    print(f"learned {len(model.commands)} commands on {model.domain_shape} from {len(frames)} frames")
    print("null commands:", s["null_commands"])
    print("redundant groups:", s["redundant_groups"])
    print("reversible pairs:", s["reversible_pairs"])
    model.save(a.out)
    print("saved", a.out)


if __name__ == "__main__":
    main()
