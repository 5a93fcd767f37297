"""Model: load/save, predict, apply, inverse; the incremental Learner."""

import numpy as np
import pytest

import diffeolab
from conftest import SHIFTS, shifted


@pytest.fixture(scope="module")
def data():
    frames, cmds = shifted()
    return frames, cmds, diffeolab.fit(frames, cmds, wrap="both", window=3)


def test_save_and_load_give_the_same_model(tmp_path, data):
    _, _, m = data
    m.save(tmp_path / "m.npz")
    back = diffeolab.Model.load(tmp_path / "m.npz")
    for k in ["commands", "phi", "gamma", "certainty", "counts"]:
        assert np.array_equal(getattr(back, k), getattr(m, k)), k
    assert back.meta == m.meta
    back.save(tmp_path / "again.npz")
    assert (tmp_path / "again.npz").read_bytes() == (tmp_path / "m.npz").read_bytes()
    inv = back.inverse
    assert inv is not None and inv["phi"].shape == m.phi.shape
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(diffeolab.DiffeolabError, match="bad.npz: not an .npz"):
        diffeolab.Model.load(tmp_path / "bad.npz")


def test_apply_and_predict_follow_the_learned_shift(data):
    frames, _, m = data
    y = frames[0]
    # command 1 rolls the scene by (0, 2): y1[r, c] = y[r, c - 2]
    assert np.array_equal(m.apply(y, 1), np.roll(y, SHIFTS[1], axis=(0, 1)))
    assert np.array_equal(m.apply(y, [1.0, -0.5]), m.apply(y, 1))
    values, gamma = m.predict(y, [1, 1, 2])
    assert values.shape == (3, 16, 20) and gamma.shape == (3, 16, 20)
    want = np.roll(y, (1, 4), axis=(0, 1))
    assert np.array_equal(values[2], want)
    assert (gamma[2] >= gamma[0]).all()
    with pytest.raises(diffeolab.DiffeolabError, match="command 9: the model has commands 0"):
        m.apply(y, 9)
    with pytest.raises(diffeolab.DiffeolabError, match="y: 3 values, the domain is 16×20"):
        m.apply(np.zeros(3), 0)


def test_a_commands_learned_inverse_undoes_it(data):
    frames, _, m = data
    inv = m.inverse["phi"]
    for j in range(4):
        # phi_j then its inverse: the identity on every cell (a torus)
        src = m.phi[j]
        back = inv[j][src[..., 0], src[..., 1]]
        r, c = np.meshgrid(np.arange(16), np.arange(20), indexing="ij")
        assert np.array_equal(back, np.stack([r, c], -1)), j


def test_the_learner_learns_as_fit_and_merges_halves(data):
    frames, cmds, m = data
    alphabet = m.commands
    whole = diffeolab.Learner((16, 20), alphabet, window=3, wrap="both")
    a = diffeolab.Learner((16, 20), alphabet, window=3, wrap="both")
    b = diffeolab.Learner((16, 20), alphabet, window=3, wrap="both")
    for k in range(len(frames) - 1):
        u = cmds[k]
        whole.update(u, frames[k], frames[k + 1])
        (a if k < 120 else b).update(u, frames[k], frames[k + 1])
    a.merge(b)
    assert a.counts == whole.counts == list(m.counts)
    for learner in (whole, a):
        got = learner.finish()
        assert np.array_equal(got.phi, m.phi) and np.array_equal(got.gamma, m.gamma)
    assert whole.state()[:2] == b"PK"
    other = diffeolab.Learner((16, 20), alphabet[:2], window=3, wrap="both")
    with pytest.raises(diffeolab.DiffeolabError, match="merge: other commands"):
        a.merge(other)
    with pytest.raises(diffeolab.DiffeolabError, match="not one of the learner's commands"):
        a.update([7.0, 7.0], frames[0], frames[1])
