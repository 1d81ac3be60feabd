"""Forward kinematics: exact recovery, noise propagation, failure reporting, validation."""

import numpy as np
import pytest

from drake_cable.model.forward_kinematics import FKResult, ForwardKinematics

# The coordinates each bundled robot solves from its lengths by default (the others: encoders).
UNKNOWN = {
    "bmarm": [0, 1, 2, 3],  # no direct actuators: every coordinate from the lengths
    "spiderarm": [0, 1, 2, 3, 4, 5],  # platform q1..q6; the arm joints from encoders
    "fastkit_planar": [4, 5, 6],  # platform q5..q7; the mobile bases q1..q4 from encoders
}


def random_pose(robot, fk, rng, scale=0.08):
    q = robot.q_initial.copy()
    q[fk.unknown] += rng.uniform(-scale, scale, len(fk.unknown))
    q[fk.known] += rng.uniform(-scale, scale, len(fk.known))  # encoders move too
    return q


@pytest.mark.parametrize("name", list(UNKNOWN))
def test_default_unknown_coordinates(robots, name):
    fk = ForwardKinematics(robots[name])
    np.testing.assert_array_equal(fk.unknown, UNKNOWN[name])
    np.testing.assert_array_equal(np.sort(np.concatenate([fk.unknown, fk.known])), np.arange(robots[name].n))


@pytest.mark.parametrize("name", list(UNKNOWN))
def test_recovers_q_from_exact_lengths(robots, name):
    robot = robots[name]
    fk = ForwardKinematics(robot)
    rng = np.random.default_rng(11)
    for _ in range(6):
        q_true = random_pose(robot, fk, rng)
        lengths = robot.cable_lengths(q_true)
        for guess in (robot.q_initial, q_true + 1e-2 * rng.standard_normal(robot.n)):
            res = fk.solve(lengths, guess, q_true[fk.known])
            assert isinstance(res, FKResult)
            assert res.converged, res.reason
            assert res.reason == ""
            assert np.max(np.abs(res.q - q_true)) < 1e-9, (name, res)
            assert res.residual < 1e-12
            assert 1 <= res.iterations <= fk.max_iterations


def test_encoders_default_to_the_warm_start(robots):
    robot = robots["spiderarm"]
    fk = ForwardKinematics(robot)
    q_true = random_pose(robot, fk, np.random.default_rng(3))
    guess = q_true.copy()
    guess[fk.unknown] = robot.q_initial[fk.unknown]
    res = fk.solve(robot.cable_lengths(q_true), guess)  # encoders=None: known coords from guess
    assert res.converged
    assert np.max(np.abs(res.q - q_true)) < 1e-9
    # Wrong encoder values give a (converged) wrong answer: the encoders are really used.
    res = fk.solve(robot.cable_lengths(q_true), guess, robot.q_initial[fk.known])
    np.testing.assert_array_equal(res.q[fk.known], robot.q_initial[fk.known])
    assert np.max(np.abs(res.q - q_true)) > 1e-3


@pytest.mark.parametrize("name", list(UNKNOWN))
def test_noise_error_matches_linearised_prediction(robots, name):
    """Linearised prediction of the error caused by length noise.

    With l_meas = l(q*) + ε, ε ~ N(0, σ² I_m), and the known coordinates exact, the
    least-squares solution to first order is δq_u = L_u⁺ ε (L_u = ∂l/∂q_u at q*, full column
    rank). Its covariance is σ² L_u⁺ L_u⁺ᵀ, so E‖δq_u‖² = σ² tr(L_u⁺ L_u⁺ᵀ) = σ² ‖L_u⁺‖_F² and
    the RMS error per unknown coordinate is

        rms_pred = σ ‖L_u⁺‖_F / √|u|.

    The empirical RMS over 50 draws estimates it with a relative standard deviation of about
    1/√(2·50) ≈ 10 % (fewer effective degrees of freedom only if one direction dominates), so
    a factor 1.5 (tighter than the factor 3 a rough check would use) is a safe bound, and
    the known coordinates must stay exactly at their encoder values.
    """
    robot = robots[name]
    fk = ForwardKinematics(robot)
    rng = np.random.default_rng(5)
    sigma = 1e-4
    q_true = random_pose(robot, fk, rng, scale=0.05)
    l_true = robot.cable_lengths(q_true)
    Lu = robot.cable_jacobian(q_true)[:, fk.unknown]
    rms_pred = sigma * np.linalg.norm(np.linalg.pinv(Lu), "fro") / np.sqrt(len(fk.unknown))
    errors = []
    for _ in range(50):
        res = fk.solve(l_true + rng.normal(0.0, sigma, robot.m), q_true, q_true[fk.known])
        assert res.converged, res.reason
        np.testing.assert_array_equal(res.q[fk.known], q_true[fk.known])
        errors.append(res.q[fk.unknown] - q_true[fk.unknown])
    rms = np.sqrt(np.mean(np.square(errors)))
    assert rms_pred / 1.5 < rms < 1.5 * rms_pred, (name, rms, rms_pred)


def test_converged_means_stationary_not_zero_residual(robots):
    """SpiderArm has 8 cables for 6 unknowns: noisy lengths leave a residual at the solution."""
    robot = robots["spiderarm"]
    fk = ForwardKinematics(robot)
    rng = np.random.default_rng(9)
    q_true = random_pose(robot, fk, rng)
    lengths = robot.cable_lengths(q_true) + rng.normal(0.0, 1e-4, robot.m)
    res = fk.solve(lengths, robot.q_initial, q_true[fk.known])
    assert res.converged, res.reason
    assert res.residual > 1e-6
    Lu = robot.cable_jacobian(res.q)[:, fk.unknown]
    r = robot.cable_lengths(res.q) - lengths
    assert np.linalg.norm(Lu.T @ r) < 1e-10
    assert res.residual == pytest.approx(np.linalg.norm(r), rel=1e-9)


def test_too_few_iterations_are_reported(robots):
    robot = robots["bmarm"]
    fk = ForwardKinematics(robot, max_iterations=1)
    q_true = robot.q_initial + 0.1
    res = fk.solve(robot.cable_lengths(q_true), robot.q_initial)
    assert not res.converged
    assert res.iterations == 1
    assert "maximum iterations" in res.reason
    assert np.all(np.isfinite(res.q))
    # the best estimate is still an improvement over the warm start
    assert np.linalg.norm(res.q - q_true) < np.linalg.norm(robot.q_initial - q_true)


@pytest.mark.parametrize("name", list(UNKNOWN))
def test_non_finite_inputs_fail_without_raising(robots, name):
    robot = robots[name]
    fk = ForwardKinematics(robot)
    lengths = robot.cable_lengths(robot.q_initial)
    bad = lengths.copy()
    bad[0] = np.nan
    for args in (
        (np.full(robot.m, np.nan), robot.q_initial),
        (bad, robot.q_initial),
        (np.full(robot.m, np.inf), robot.q_initial),
        (lengths, np.full(robot.n, np.nan)),
    ):
        res = fk.solve(*args)
        assert not res.converged
        assert res.reason != ""
    res = fk.solve(bad, robot.q_initial)
    np.testing.assert_array_equal(res.q, robot.q_initial)
    if len(fk.known):
        res = fk.solve(lengths, robot.q_initial, np.full(len(fk.known), np.nan))
        assert not res.converged and "encoder" in res.reason


def test_unobservable_coordinates_are_rejected(robots):
    with pytest.raises(ValueError, match="shoulder.Rz"):  # an arm joint moves no cable
        ForwardKinematics(robots["spiderarm"], unknown=[0, 1, 2, 3, 4, 5, 6])
    with pytest.raises(ValueError, match="base_1.Px"):
        ForwardKinematics(robots["fastkit_planar"], unknown=[0, 4, 5, 6])
    with pytest.raises(ValueError, match="cannot determine"):  # 8 lengths, 12 unknowns
        ForwardKinematics(robots["spiderarm"], unknown=range(12))
    with pytest.raises(ValueError, match="repeated"):
        ForwardKinematics(robots["bmarm"], unknown=[0, 0, 1])


def test_custom_unknown_set(robots):
    """FASTKIT's second base moves cables: with 4 lengths it can be solved from them too."""
    robot = robots["fastkit_planar"]
    fk = ForwardKinematics(robot, unknown=[3, 4, 5, 6])
    np.testing.assert_array_equal(fk.known, [0, 1, 2])
    q_true = robot.q_initial + np.array([0.0, 0.0, 0.0, 0.05, -0.04, 0.03, 0.02])
    res = fk.solve(robot.cable_lengths(q_true), robot.q_initial, q_true[:3])
    assert res.converged, res.reason
    assert np.max(np.abs(res.q - q_true)) < 1e-9
