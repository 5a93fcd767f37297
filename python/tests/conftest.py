"""Shared data for the diffeolab tests: seeded frames moved by known shifts,
and the CLI binary (for the byte-for-byte comparisons)."""

import os
import pathlib
import shutil

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

# Command k of SHIFTS moves the scene by (rows, cols) on a torus.
SHIFTS = [(0, 0), (0, 2), (1, 0), (0, -2)]


def shifted(t=240, h=16, w=20, hold=5, dims=2, seed=3):
    """(frames (t, h, w) float32, commands (t, dims)): command j = (t // hold) % 4
    held `hold` frames, its value row [j, -j/2, j, ...] of `dims` columns."""
    rng = np.random.default_rng(seed)
    y = rng.random((h, w)).astype(np.float32)
    frames, cmds = [], []
    for k in range(t):
        frames.append(y)
        j = (k // hold) % len(SHIFTS)
        cmds.append([j, -j / 2, j][:dims] + [j] * max(0, dims - 3))
        y = np.roll(y, SHIFTS[j], axis=(0, 1))
    return np.stack(frames), np.array(cmds, dtype=np.float64)


def cli():
    """The diffeolab binary: $DIFFEOLAB, else the repo's target/{release,debug}.
    Missing: a skip, or a failure under CI=true."""
    for c in [os.environ.get("DIFFEOLAB"), REPO / "target/release/diffeolab", REPO / "target/debug/diffeolab"]:
        if c and pathlib.Path(c).is_file():
            return str(c)
    found = shutil.which("diffeolab")
    if found:
        return found
    if os.environ.get("CI"):
        pytest.fail("no diffeolab binary: build it (cargo build) or set DIFFEOLAB")
    pytest.skip("no diffeolab binary (cargo build, or set DIFFEOLAB)")
