"""Each example runs and gives physically sensible numbers (short runs)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
pytestmark = pytest.mark.integration


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_fmu2slave_loop(project_fmus):
    rows = _load("fmu2slave_loop").loop(project_fmus["occupant"], duration=1.5)
    t, a, head = np.array(rows).T
    assert t[-1] == pytest.approx(1.5)
    # a 2 Hz input, well below the body's resonance: the head follows it with a gain near 1
    late = t > 0.75
    gain = np.std(head[late]) / np.std(a[late])
    assert 0.8 < gain < 1.5


def test_fmu2slave_fast_loop_gives_the_same_numbers(project_fmus):
    example = _load("fmu2slave_loop")
    slow = np.array(example.loop(project_fmus["occupant"], duration=0.5))
    fast = np.array(example.fast_loop(project_fmus["occupant"], duration=0.5))
    np.testing.assert_array_equal(fast[:, :3], slow)
    assert np.std(fast[:, 3]) > 0.05  # trunk.a_z moves too


def test_run_fmu_fmpy(project_fmus, tmp_path):
    res = _load("run_fmu_fmpy").run(project_fmus["occupant"], duration=2.0, show_plot=False,
                                    plot_path=tmp_path / "p.png")
    assert len(res) == 2001 and (tmp_path / "p.png").stat().st_size > 10_000
    assert np.std(res["head.a_z"]) > 0.1 and abs(np.mean(res["seat.F_z"]) + 75 * 9.80665) < 20
