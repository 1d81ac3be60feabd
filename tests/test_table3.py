"""The outcomes of the paper's Table III scenarios (TCST 2023, §VII)."""

import numpy as np
import pytest

from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.runner import run_scenario


@pytest.fixture(scope="module")
def runs():
    names = (
        "bmarm_star",
        "bmarm_star_twisted",
        "bmarm_star_twisted_avoid",
        "spiderarm_rose",
        "fastkit_helix",
    )
    return {name: run_scenario(name) for name in names}


def K(run):
    return ControllerDiagnostics(run.trace["diagnostics"].T).manipulability


def test_row1_bmarm_star_succeeds(runs):
    assert runs["bmarm_star"].success
    assert runs["bmarm_star"].summary["max_tracking_error"] < 0.01


def test_rows2_and_3_twisted_start_and_manipulability_avoidance(runs):
    """The twist lowers K(q); with the avoidance on (row 3) K stays higher than without (row 2).

    The paper's row 2 diverges; ours does not (K stays near its start value, see the note).
    """
    row1, row2, row3 = runs["bmarm_star"], runs["bmarm_star_twisted"], runs["bmarm_star_twisted_avoid"]
    assert K(row2).min() < K(row1).min()
    assert row3.success
    assert K(row3).min() > K(row2).min()
    assert K(row3).mean() > K(row2).mean() + 1e-3


def test_row4_spiderarm_rose_keeps_clear_of_the_cables(runs):
    run = runs["spiderarm_rose"]
    assert run.success, run.summary["failure_reason"]
    delta = ControllerDiagnostics(run.trace["diagnostics"].T).delta_min
    assert np.all(delta > 0.1)
    f = run.trace["a"][:, :8]
    assert f.min() >= 1.0 - 1e-9 and f.max() <= 500.0 + 1e-9
    assert run.summary["duration"] == 20.0 and run.summary["control_rate_hz"] == 100.0


def test_row5_fastkit_helix_succeeds(runs):
    run = runs["fastkit_helix"]
    assert run.success, run.summary["failure_reason"]
    assert run.summary["control_rate_hz"] == 200.0
