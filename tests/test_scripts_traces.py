"""scripts/traces.py: the one-ulp nudge of q0 (the rounding floor) and the comparison that
prints it beside each difference."""

import importlib.util
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("traces", REPO / "scripts" / "traces.py")
traces = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(traces)


def test_the_nudge_moves_every_nonzero_coordinate_by_one_ulp_exactly():
    option, value = traces.nudged_start("bmarm_star")  # q_initial [0.18, 0, 0, -0.45]
    assert option == "--set" and value.startswith("q_initial=")
    nudged = yaml.safe_load(value.split("=", 1)[1])  # as the command line reads it
    assert nudged[1:3] == [0.0, 0.0]
    assert nudged[0] == np.nextafter(0.18, np.inf) and nudged[0] != 0.18
    assert nudged[3] == np.nextafter(-0.45, np.inf) and nudged[3] != -0.45


def _trace(folder: Path, a: np.ndarray) -> None:
    folder.mkdir(parents=True)
    np.savez(folder / "trace.npz", a=a, t=np.arange(len(a), dtype=float))


def test_compare_prints_the_rounding_floor_beside_each_difference(tmp_path, capsys):
    a = np.linspace(0.0, 1.0, 5)
    _trace(tmp_path / "old" / "case", a)
    _trace(tmp_path / "new" / "case", a + np.array([0, 0, 4e-8, 0, 0]))
    _trace(tmp_path / "nudged" / "case", a + np.array([0, 1e-8, 0, 0, 0]))
    status = traces.compare(tmp_path / "old", tmp_path / "new", tmp_path / "nudged")
    out = capsys.readouterr().out
    assert status == 0  # a difference, not a mismatch of shapes or names
    assert "case/trace.npz: max |d| = 4e-08 (rounding floor: max |d| = 1e-08, 4× the floor)" in out
    traces.compare(tmp_path / "old", tmp_path / "old", tmp_path / "nudged")
    assert "bit-identical (rounding floor: max |d| = 1e-08)" in capsys.readouterr().out
