"""Trajectory performance P and its normalisations."""

import math

import numpy as np
import pytest

from drake_cable.learning.performance import Normalizer, performance_parts, score


def test_parts_are_frobenius_norms():
    trace = {"e": np.array([[3.0, 0.0], [0.0, 4.0]]), "a": np.array([[1.0, 2.0, 2.0], [0.0, 0.0, 0.0]])}
    parts = performance_parts(trace, m=2, p=1)
    assert parts["E"] == pytest.approx(5.0)
    assert parts["C"] == pytest.approx(math.sqrt(5.0))
    assert parts["D"] == pytest.approx(2.0)
    assert math.isnan(performance_parts(trace, m=3, p=0)["D"])


def test_baseline_normalisation_gives_sum_of_weights_at_theta0():
    n = Normalizer("baseline", ("E", "C"))
    base = {"E": 0.2, "C": 400.0, "D": math.nan}
    n.observe(base, True)
    n.observe({"E": 0.1, "C": 100.0}, True)  # later rollouts do not move the baseline
    weights = {"E": 1.0, "C": 1.0}
    assert score(base, True, weights, n) == pytest.approx(2.0)
    assert score({"E": 0.1, "C": 200.0}, True, weights, n) == pytest.approx(1.0)


def test_running_minimum_normalisation():
    n = Normalizer("running_min", ("E", "C"))
    n.observe({"E": 0.2, "C": 400.0}, True)
    n.observe({"E": 0.4, "C": 100.0}, True)
    n.observe({"E": 0.01, "C": 1.0}, False)  # failures never set a minimum
    assert n.values == {"E": 0.2, "C": 100.0}


def test_failed_or_nonfinite_rollouts_score_infinity():
    weights = {"E": 1.0, "C": 1.0}
    assert score({"E": 0.1, "C": 1.0}, False, weights, None) == math.inf
    assert score({"E": math.nan, "C": 1.0}, True, weights, None) == math.inf
    state = Normalizer("baseline", ("E",), {"E": 2.0}).state_dict()
    assert Normalizer.from_state_dict(state).values == {"E": 2.0}
