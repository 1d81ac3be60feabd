"""Compass pattern search (TCST 2023 Algorithm 1): poll order, step halving, bounds, inf scores, resume."""

import json
import math

import numpy as np
import pytest

from drake_cable.learning.optimizer import Optimizer
from drake_cable.learning.optimizers import optimizer_from_state
from drake_cable.learning.pattern_search import PatternSearch

C = np.array([1.0, 2.0, 3.0, 0.5])
A = np.array([1.3, -2.1, 0.7, 3.3])


def bowl(theta):
    return float(np.sum(C * (theta - A) ** 2))


def run(opt, objective, record=None):
    """ask → evaluate → tell until done; optionally record (candidates, best_score) per iteration."""
    while not opt.done:
        candidates = opt.ask()
        opt.tell(candidates, [objective(c) for c in candidates])
        if record is not None:
            record.append(([c.copy() for c in candidates], opt.best_score))
    return opt


def assert_json_types(value):
    if isinstance(value, dict):
        for key, item in value.items():
            assert isinstance(key, str)
            assert_json_types(item)
    elif isinstance(value, list):
        for item in value:
            assert_json_types(item)
    else:
        assert value is None or type(value) in (bool, int, float, str), type(value)


def test_is_an_optimizer():
    assert issubclass(PatternSearch, Optimizer)
    opt = PatternSearch(np.zeros(3))
    assert opt.dimension == 3
    assert opt.evaluations_per_iteration == 7
    assert opt.iteration == 0 and opt.best_theta is None and opt.best_score == math.inf


def test_poll_order_is_centre_then_plus_minus_each_coordinate():
    opt = PatternSearch([1.0, 2.0], step=0.5)
    asked = opt.ask()
    expected = [[1.0, 2.0], [1.5, 2.0], [0.5, 2.0], [1.0, 2.5], [1.0, 1.5]]
    assert [c.tolist() for c in asked] == expected
    asked[0][0] = 99.0  # ask returns copies
    assert opt.ask()[0].tolist() == [1.0, 2.0]


def test_bowl_converges_with_2d_plus_1_evaluations_per_iteration():
    opt = PatternSearch(
        np.zeros(4), step=1.0, lower=[-5] * 4, upper=[5] * 4, max_iterations=60, step_tolerance=1e-4
    )
    record = []
    run(opt, bowl, record)
    assert all(len(candidates) == 2 * 4 + 1 for candidates, _ in record)
    bests = [best for _, best in record]
    assert all(b1 <= b0 for b0, b1 in zip(bests, bests[1:]))
    assert [h["best_score"] for h in opt.history] == bests
    assert opt.iteration == len(record) and opt.step < 1e-4
    assert np.max(np.abs(opt.best_theta - A)) <= opt.step
    assert opt.best_score < 1e-3
    assert opt.best_score == bowl(opt.best_theta)


def test_box_constrained_minimum_is_the_corner():
    a = np.array([3.0, -4.0])
    opt = PatternSearch([0.0, 0.0], lower=[-1, -1], upper=[1, 1])
    record = []
    run(opt, lambda t: float(np.sum((t - a) ** 2)), record)
    for candidates, _ in record:
        for c in candidates:
            assert np.all(c >= -1.0) and np.all(c <= 1.0)
    np.testing.assert_allclose(opt.best_theta, [1.0, -1.0], atol=1e-6)
    np.testing.assert_allclose(opt.center, [1.0, -1.0], atol=1e-6)


def test_one_sided_infinite_bounds():
    opt = PatternSearch([0.0, 0.0], lower=[-math.inf, 0.0], upper=[math.inf, math.inf], step_tolerance=1e-3)
    run(opt, lambda t: float((t[0] + 2.5) ** 2 + (t[1] + 1.0) ** 2))
    np.testing.assert_allclose(opt.best_theta, [-2.5, 0.0], atol=1e-3)


def test_spiderarm_setting_is_435_evaluations():
    theta0 = [0.0] * 12 + [math.log(1e-6), math.log(1e-2)]
    opt = PatternSearch(theta0, step=1.0, max_iterations=15)
    assert opt.evaluations_per_iteration == 29
    evaluations = 0
    while not opt.done:
        candidates = opt.ask()
        evaluations += len(candidates)
        opt.tell(candidates, [float(np.sum(c)) for c in candidates])  # keeps improving: never halves
    assert evaluations == 435 and opt.iteration == 15
    assert opt.step == 1.0


def test_step_halves_when_no_poll_point_improves():
    opt = PatternSearch(A, step=1.0, max_iterations=5, step_tolerance=0.0)
    run(opt, bowl)
    assert [h["step"] for h in opt.history] == [1.0, 0.5, 0.25, 0.125, 0.0625]
    assert not any(h["accepted"] for h in opt.history)
    assert opt.step == 1.0 / 32
    np.testing.assert_array_equal(opt.center, A)
    np.testing.assert_array_equal(opt.best_theta, A)


def test_a_tie_with_the_centre_is_not_an_improvement():
    opt = PatternSearch([0.0, 0.0], max_iterations=3, step_tolerance=0.0)
    run(opt, lambda t: 1.0)
    assert opt.step == 0.125 and opt.center.tolist() == [0.0, 0.0]
    assert opt.best_theta.tolist() == [0.0, 0.0]  # ties: earliest


def test_ties_between_compass_points_go_to_the_first():
    opt = PatternSearch([0.0, 0.0], max_iterations=1)
    run(opt, lambda t: -float(np.sum(np.abs(t))))  # all four compass points score -1
    assert opt.center.tolist() == [1.0, 0.0] and opt.center_score == -1.0
    assert opt.best_theta.tolist() == [1.0, 0.0]


def test_stops_on_step_tolerance():
    opt = PatternSearch([0.0], step=1.0, max_iterations=100, step_tolerance=0.1)
    run(opt, lambda t: float(t[0] ** 2))
    assert opt.iteration == 4 and opt.step == 0.0625
    with pytest.raises(RuntimeError):
        opt.ask()


def test_rho_demands_a_relative_decrease():
    # centre 1.0, best compass point 0.9: accepted with rho = 1, rejected with rho = 0.8
    f = lambda t: 1.0 - 0.1 * t[0] if t[0] > 0 else 1.0  # noqa: E731
    strict = PatternSearch([0.0], max_iterations=1)
    run(strict, f)
    assert strict.history[0]["accepted"] and strict.center.tolist() == [1.0]
    relative = PatternSearch([0.0], max_iterations=1, rho=0.8)
    run(relative, f)
    assert not relative.history[0]["accepted"] and relative.step == 0.5


def test_inf_scores_never_crash_and_never_win():
    def f(t):  # fails for t[0] > 0.6
        return math.inf if t[0] > 0.6 else float(np.sum((t - 1.0) ** 2))

    opt = PatternSearch([0.0, 0.0], step=1.0, step_tolerance=1e-3, max_iterations=50)
    record = []
    run(opt, f, record)
    assert math.isfinite(opt.best_score)
    assert opt.best_theta[0] <= 0.6
    assert opt.best_score == f(opt.best_theta)
    for entry in opt.history:
        assert math.isfinite(entry["center_score"])  # the centre never moved to a failed point
    np.testing.assert_allclose(opt.best_theta, [0.6, 1.0], atol=2e-3)


def test_failed_centre_accepts_the_best_finite_compass_point():
    def f(t):  # the start fails; only t[0] >= 1 is feasible
        return math.inf if t[0] < 0.5 else float(t[1] ** 2 + 5.0)

    opt = PatternSearch([0.0, 0.0], step=1.0, max_iterations=1)
    run(opt, f)
    assert opt.history[0]["center_score"] == math.inf and opt.history[0]["accepted"]
    assert opt.center.tolist() == [1.0, 0.0] and opt.center_score == 5.0
    assert opt.best_score == 5.0 and opt.best_theta.tolist() == [1.0, 0.0]


def test_all_inf_and_nan_scores():
    opt = PatternSearch([0.0, 0.0], max_iterations=4, step_tolerance=0.0)
    run(opt, lambda t: math.nan if t[1] > 0 else math.inf)
    assert opt.best_score == math.inf
    assert opt.best_theta.tolist() == [0.0, 0.0]  # earliest of the all-inf ties
    assert opt.center.tolist() == [0.0, 0.0] and opt.step == 1.0 / 16
    assert not any(h["accepted"] for h in opt.history)

    opt = PatternSearch([0.0], max_iterations=1)
    opt.tell(opt.ask(), [1.0, math.nan, 2.0])  # NaN is +inf: never better than a finite score
    assert opt.best_score == 1.0 and opt.step == 0.5


def test_state_dict_round_trip_is_bit_identical():
    kwargs = dict(
        step=0.7, lower=[-5, -5, -1, -5], upper=[5, 5, 5, 2.5], max_iterations=40, step_tolerance=1e-5
    )
    reference = PatternSearch(np.zeros(4), **kwargs)
    record = []
    run(reference, bowl, record)
    assert len(record) > 10
    for k in (0, 3, 10):
        opt = PatternSearch(np.zeros(4), **kwargs)
        for _ in range(k):
            candidates = opt.ask()
            opt.tell(candidates, [bowl(c) for c in candidates])
        state = opt.state_dict()
        assert state["kind"] == "pattern_search"
        assert_json_types(state)
        resumed = optimizer_from_state(json.loads(json.dumps(state)))
        assert isinstance(resumed, PatternSearch) and resumed.iteration == k
        rest = []
        run(resumed, bowl, rest)
        assert len(rest) == len(record) - k
        for (got, _), (want, _) in zip(rest, record[k:]):
            assert all(np.array_equal(g, w) for g, w in zip(got, want))
        assert np.array_equal(resumed.best_theta, reference.best_theta)
        assert resumed.best_score == reference.best_score and resumed.step == reference.step
        assert resumed.history == reference.history
        assert resumed.state_dict() == reference.state_dict()


def test_state_dict_with_infinite_values_survives_json():
    opt = PatternSearch([0.0, 0.0], lower=[-math.inf, 0.0])
    opt.tell(opt.ask(), [math.inf] * 5)
    state = json.loads(json.dumps(opt.state_dict()))
    resumed = PatternSearch.from_state_dict(state)
    assert resumed.best_score == math.inf and resumed.lower.tolist() == [-math.inf, 0.0]
    assert all(np.array_equal(a, b) for a, b in zip(resumed.ask(), opt.ask()))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(theta0=[]), "theta0"),
        (dict(theta0=[[0.0, 1.0]]), "theta0"),
        (dict(theta0=[0.0, math.nan]), "theta0"),
        (dict(theta0=[0.0, math.inf]), "theta0"),
        (dict(theta0=[0.0, 0.0], lower=[-1.0]), "lower"),
        (dict(theta0=[0.0, 0.0], upper=[1.0, 1.0, 1.0]), "upper"),
        (dict(theta0=[0.0, 0.0], lower=[-1.0, math.nan]), "lower"),
        (dict(theta0=[0.0, 0.0], lower=[-1.0, 2.0], upper=[1.0, 1.0]), "lower"),
        (dict(theta0=[0.0, 3.0], lower=[-1.0, -1.0], upper=[1.0, 1.0]), "theta0"),
        (dict(theta0=[0.0], step=0.0), "step"),
        (dict(theta0=[0.0], step=-1.0), "step"),
        (dict(theta0=[0.0], step=math.nan), "step"),
        (dict(theta0=[0.0], step=1e-3), "step"),
        (dict(theta0=[0.0], max_iterations=0), "max_iterations"),
        (dict(theta0=[0.0], max_iterations=2.5), "max_iterations"),
        (dict(theta0=[0.0], rho=0.0), "rho"),
        (dict(theta0=[0.0], rho=1.5), "rho"),
        (dict(theta0=[0.0], step_tolerance=-1.0), "step_tolerance"),
    ],
)
def test_bad_arguments_raise(kwargs, name):
    with pytest.raises(ValueError, match=name):
        PatternSearch(**kwargs)


def test_tell_must_get_the_last_ask():
    opt = PatternSearch([0.0, 0.0])
    candidates = opt.ask()
    scores = [1.0] * 5
    with pytest.raises(ValueError, match="candidates"):
        opt.tell(candidates[:-1], scores[:-1])
    with pytest.raises(ValueError, match="candidates"):
        opt.tell(candidates[::-1], scores)
    with pytest.raises(ValueError, match="candidates"):
        opt.tell([c + 1e-12 for c in candidates], scores)
    with pytest.raises(ValueError, match="scores"):
        opt.tell(candidates, scores[:-1])
    with pytest.raises(ValueError, match="scores"):
        opt.tell(candidates, [1.0, 1.0, "bad", 1.0, 1.0])
    assert opt.iteration == 0
    opt.tell(candidates, [0.0, 1.0, 1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="candidates"):
        opt.tell(candidates, scores)  # the ask after a halving has a new step
    assert opt.iteration == 1


def test_bad_states_raise():
    with pytest.raises(ValueError, match="kind"):
        optimizer_from_state({"kind": "simulated_annealing"})
    with pytest.raises(ValueError, match="kind"):
        PatternSearch.from_state_dict({"kind": "particle_swarm"})
    state = PatternSearch([0.0]).state_dict()
    del state["center"]
    with pytest.raises(ValueError, match="center"):
        PatternSearch.from_state_dict(state)
