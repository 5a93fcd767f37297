#!/usr/bin/env python3
"""Check that one command undoes another: compose their learned maps.

Learns a model of a seeded scene panned left, right and held still (or loads
--model), then for every pair of commands (a, b) applies a then b to a fresh
image and prints the fraction of cells that come back where they were, next
to the learned inverse of a (from the reversed tuples). A pair that is
reversible comes back on (nearly) every cell away from the border.

    python3 examples/python/check_inverse.py [--model model.npz]
"""
import argparse

import numpy as np

import diffeolab


def seeded_model():
    rng = np.random.default_rng(2)
    y = rng.random((20, 40)).astype(np.float32)
    frames, cmds = [], []
    for k in range(240):
        frames.append(y)
        u = [0.0, 1.0, -1.0][(k // 6) % 3]
        cmds.append([u])
        y = np.roll(y, int(2 * u), axis=1)
    return diffeolab.fit(np.stack(frames), np.array(cmds), wrap="cols", window=3)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model")
    a = ap.parse_args()
    m = diffeolab.Model.load(a.model) if a.model else seeded_model()
    h, w = m.domain_shape
    probe = np.arange(h * w, dtype=np.float32).reshape(m.gamma.shape[1:]).squeeze()
    n = len(m.commands)
    for i in range(n):
        for j in range(n):
            back = m.apply(m.apply(probe, i), j)
            frac = float(np.mean(back == probe))
            print(f"{m.commands[i].tolist()} then {m.commands[j].tolist()}: {100 * frac:5.1f} % of cells back")
    inv = m.inverse
    if inv is not None:
        for i in range(n):
            src = m.phi[i]
            back = inv["phi"][i][src[..., 0], src[..., 1]]
            r, c = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
            frac = float(np.mean((back[..., 0] == r) & (back[..., 1] == c)))
            print(f"{m.commands[i].tolist()} then its learned inverse: {100 * frac:5.1f} % of cells back")
    print("structure:", {k: m.structure()[k] for k in ["null_commands", "reversible_pairs"]})


if __name__ == "__main__":
    main()
