"""``bench ilc --baseline``: this code against another checkout, the same rollouts side by side."""

import sys

import pytest

from drake_cable.bench.ilc import bench_ilc_against
from drake_cable.bench.timing import format_table
from drake_cable.errors import InputError


@pytest.mark.slow
def test_against_a_baseline_checkout_the_same_rollouts_give_the_same_P(tmp_path):
    # this code as its own baseline: a checkout whose .venv/bin/python is this interpreter
    python = tmp_path / ".venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
    python.chmod(0o755)
    rows = bench_ilc_against(tmp_path, "bmarm_helix_ilc", rollouts=2, passes=1, duration=0.2)
    assert [r["version"] for r in rows] == ["this code", f"baseline {tmp_path}"]
    assert all(r["same_P"] == "yes" and r["rollouts"] == "1 x 2" for r in rows)
    assert all(r["repeatable"] == "yes" and r["P_vs_baseline"] == "bit-identical" for r in rows)
    assert float(rows[0]["speed_up"].split("x")[0]) > 0 and rows[1]["speed_up"] == "1 (baseline)"
    assert "baseline" in format_table(rows, "bench ilc --baseline", "")  # as the CLI prints it


def test_a_baseline_without_its_venv_is_named(tmp_path):
    with pytest.raises(InputError, match=r"no \.venv/bin/python; make one"):
        bench_ilc_against(tmp_path)


def test_the_parts_are_compared_relatively():
    from drake_cable.bench.ilc import _largest_relative_difference

    same = [["1.5", "2.0", "0.25"]]
    assert _largest_relative_difference(same, same) == 0.0
    moved = [["1.5", "2.0000000002", "0.25"]]
    assert _largest_relative_difference(moved, same) == pytest.approx(1e-10, rel=1e-3)
