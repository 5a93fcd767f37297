"""The scripts of examples/python run and find what they say they find."""

import subprocess
import sys

from conftest import REPO

EXAMPLES = REPO / "examples/python"


def run(script, *args, cwd):
    p = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_learn_from_video_finds_the_still_and_the_two_pans(tmp_path):
    out = run("learn_from_video.py", "--out", str(tmp_path / "m.npz"), cwd=tmp_path)
    assert "null commands: [[0.0]]" in out, out
    assert "reversible pairs: [[[-2.0], [2.0]]]" in out, out
    assert (tmp_path / "m.npz").is_file()


def test_plot_flow_reports_the_shift(tmp_path):
    out = run("plot_flow.py", "--out", str(tmp_path / "flow.png"), cwd=tmp_path)
    assert "mean pull-back displacement (rows, cols) = [-1.0, -2.0" in out, out
    assert "wrote" in out or "matplotlib is not installed" in out, out


def test_check_inverse_finds_left_undoes_right(tmp_path):
    out = run("check_inverse.py", cwd=tmp_path)
    assert "[1.0] then [-1.0]: 100.0 % of cells back" in out, out
    assert "[1.0] then its learned inverse: 100.0 % of cells back" in out, out
