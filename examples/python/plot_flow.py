#!/usr/bin/env python3
"""Plot one command's learned flow: where each cell's value comes from.

Learns a model of a seeded scene that is zoomed and panned (or loads your
model.npz with --model) and draws command COMMAND's pull-back displacement
as arrows over its uncertainty Γ, with matplotlib if it is installed (else it
says so and prints the mean displacement only).

    python3 examples/python/plot_flow.py [--model model.npz] [--command 1] [--out flow.png]
"""
import argparse

import numpy as np

import diffeolab


def seeded_model():
    rng = np.random.default_rng(1)
    h, w = 24, 32
    y = rng.random((h, w)).astype(np.float32)
    frames, cmds = [], []
    for k in range(200):
        frames.append(y)
        j = (k // 5) % 2
        cmds.append([float(j)])
        y = np.roll(y, (j, 2 * j), axis=(0, 1))
    return diffeolab.fit(np.stack(frames), np.array(cmds), wrap="both", window=3)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model")
    ap.add_argument("--command", type=int, default=1)
    ap.add_argument("--out", default="flow.png")
    a = ap.parse_args()
    m = diffeolab.Model.load(a.model) if a.model else seeded_model()
    j = a.command
    phi = m.phi[j].astype(float)
    h, w = m.domain_shape
    r, c = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    # the displacement to the source cell (sub-cell when the flow was computed)
    disp = m.flow[j] if m.flow is not None else np.stack([phi[..., 0] - r, phi[..., 1] - c], -1)
    print(f"command {m.commands[j].tolist()}: mean pull-back displacement (rows, cols) =",
          np.round(disp.reshape(-1, 2).mean(0), 3).tolist())
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    im = ax.imshow(m.gamma[j], cmap="viridis", origin="upper")
    ax.quiver(c, r, disp[..., 1], -disp[..., 0], angles="xy", color="white", label="pull-back displacement")
    fig.colorbar(im, ax=ax, label="Γ (larger = less certain)")
    ax.set_title(f"Flow of command {m.commands[j].tolist()}")
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    ax.legend(loc="upper right")
    fig.savefig(a.out, dpi=100)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
