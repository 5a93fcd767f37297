"""fit from NumPy: known shifts recovered, any command dimension and frame
dtype, errors with the CLI's messages, and the CLI's bytes."""

import json
import subprocess

import numpy as np
import pytest

import diffeolab
from conftest import SHIFTS, cli, shifted


def expected_phi(h, w, dr, dc):
    r, c = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    return np.stack([(r - dr) % h, (c - dc) % w], axis=-1)


def test_known_shifts_are_recovered_exactly():
    frames, cmds = shifted()
    m = diffeolab.fit(frames, cmds, wrap="both", window=3)
    assert m.commands.shape == (4, 2)
    assert m.phi.shape == (4, 16, 20, 2) and m.phi.dtype == np.int32
    for j, (dr, dc) in enumerate(SHIFTS):
        # commands are sorted by value: row j is command j here
        assert np.array_equal(m.phi[j], expected_phi(16, 20, dr, dc)), j
    assert m.gamma.shape == (4, 16, 20) and m.certainty.shape == (4, 16, 20)
    assert m.counts.sum() > 0
    s = m.structure()
    assert s["null_commands"] == [[0.0, 0.0]]
    assert s["reversible_pairs"] == [[[1.0, -0.5], [3.0, -1.5]]]
    assert "detection" in s and "tables" in s


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_commands_of_one_two_or_three_columns(dims):
    frames, cmds = shifted(dims=dims)
    m = diffeolab.fit(frames, cmds, wrap="both", window=3)
    assert m.commands.shape == (4, dims)
    assert np.array_equal(m.phi[1], expected_phi(16, 20, *SHIFTS[1]))


def test_float64_and_uint8_frames_fit_like_float32():
    frames, cmds = shifted()
    a = diffeolab.fit(frames, cmds, wrap="both", window=3)
    b = diffeolab.fit(frames.astype(np.float64), cmds, wrap="both", window=3)
    assert np.array_equal(a.phi, b.phi) and np.array_equal(a.gamma, b.gamma)
    u8 = diffeolab.fit((frames * 255).astype(np.uint8), cmds, wrap="both", window=3)
    assert u8.meta["learner"]["images"] == "u8"
    assert np.array_equal(u8.phi, a.phi)
    # a Fortran-order float32 array is read like its C-order copy
    f = diffeolab.fit(np.asfortranarray(frames), cmds, wrap="both", window=3)
    assert np.array_equal(f.phi, a.phi)


def test_bad_input_is_refused_with_the_clis_words():
    frames, cmds = shifted(t=40)
    cases = [
        (dict(frames=frames.astype(np.int16)), "dtype int16: frames must be float32, float64 or uint8"),
        (dict(frames=frames[0, 0]), "frames: shape [20]: frames must be (T, H, W) or (T, N)"),
        (dict(commands=cmds[:10]), "10 command rows for 40 frames"),
        (dict(interval=40), "--interval 40: must be in [1, 39]"),
        (dict(contrast=0.5), "contrast 0.5: must be a finite number in (1, 1e6]"),
        (dict(wrap="diagonal"), "must be rows, cols, both or none"),
        (dict(method="best"), "method best: must be paper"),
        (dict(min_tuples=1000), "too few tuples (at least 1000 per command)"),
    ]
    nan = frames.copy()
    nan[3, 2, 1] = np.nan
    cases.append((dict(frames=nan), "frames: frame 3, cell 41: NaN is not a finite value"))
    for change, words in cases:
        args = dict(frames=frames, commands=cmds)
        args.update(change)
        f, c = args.pop("frames"), args.pop("commands")
        with pytest.raises(diffeolab.DiffeolabError) as e:
            diffeolab.fit(f, c, **args)
        assert words in str(e.value), (change.keys(), str(e.value))
    assert issubclass(diffeolab.DiffeolabError, ValueError)


@pytest.mark.parametrize("dims,dtype", [(1, "float32"), (2, "float32"), (3, "float64"), (2, "uint8")])
def test_a_model_saved_from_python_has_the_bytes_of_diffeolab_fit(tmp_path, dims, dtype):
    frames, cmds = shifted(t=120, dims=dims)
    if dtype == "uint8":
        frames = (frames * 255).astype(np.uint8)
    else:
        frames = frames.astype(dtype)
    fp, cp = tmp_path / "frames.npy", tmp_path / "commands.csv"
    np.save(fp, frames)
    np.savetxt(cp, cmds, delimiter=",", fmt="%.17g")
    out = tmp_path / "cli"
    run = subprocess.run(
        [cli(), "fit", "--frames", str(fp), "--commands", str(cp), "--out", str(out), "--wrap", "both", "--search-radius", "3,3"],
        capture_output=True, text=True,
    )
    assert run.returncode == 0, run.stderr
    m = diffeolab.fit(frames, cmds, wrap="both", window=(3, 3), source={"frames": str(fp), "commands": str(cp)})
    m.save(tmp_path / "py.npz")
    assert (tmp_path / "py.npz").read_bytes() == (out / "model.npz").read_bytes()
    back = diffeolab.Model.load(out / "model.npz")
    assert np.array_equal(back.phi, m.phi) and np.array_equal(back.commands, m.commands)


def test_structure_equals_analyse(tmp_path):
    # bounded axes and noise: the four methods give different tables
    frames, cmds = shifted(t=160)
    frames = frames + np.random.default_rng(5).normal(0, 0.05, frames.shape).astype(np.float32)
    m = diffeolab.fit(frames, cmds, window=3)
    m.save(tmp_path / "model.npz")
    out = tmp_path / "an"
    run = subprocess.run([cli(), "analyse", str(tmp_path / "model.npz"), "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    summary = json.loads((out / "summary.json").read_text())
    for method, want in summary["methods"].items():
        got = m.structure(method=method, contrast=summary["contrast"])
        for k in ["null_commands", "redundant_groups", "reversible_pairs"]:
            assert got[k] == want[k], (method, k, got[k], want[k])
        # summary.json rounds to 6 decimals
        for k in ["distance", "anti_distance"]:
            assert np.allclose(got["tables"][k], want[k], rtol=0, atol=6e-7), (method, k)
    with pytest.raises(diffeolab.DiffeolabError, match="contrast 1: must be"):
        m.structure(contrast=1.0)
