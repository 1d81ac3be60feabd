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


# A measurement recorded in a SpiderArm rose run (σ = 0.1 mm): L_u has condition number ≈ 350
# there, so the iteration converges only linearly and the gradient test alone is not met in
# 20 iterations although the estimate no longer changes at the noise's scale.
ILL_CONDITIONED_LENGTHS = [
    1.932736531333058, 1.5939114039559001, 1.3857198028002777, 1.3895484754148006,
    1.1388014477927317, 1.8305719113174261, 1.7623188684046067, 1.9938511008637936,
]  # fmt: skip
ILL_CONDITIONED_GUESS = [
    1.6086552902580136, 0.9689223629927739, 1.1015157421262687, 0.005879944266541429,
    -0.38071189720824583, 0.01619559405755904, -0.1941581837848332, 0.43106657787214564,
    -0.6018774857374221, 0.6138164466174872, -1.326841237765719, -0.11742713339221972,
]  # fmt: skip
ILL_CONDITIONED_ENCODERS = [
    -0.194651613554189, 0.43013794529163446, -0.604922185972882, 0.6208827704201407,
    -1.3270878304887088, -0.11821756931130327,
]  # fmt: skip


def test_ill_conditioned_noisy_solve_converges_by_the_cost_test(robots):
    robot = robots["spiderarm"]
    args = (ILL_CONDITIONED_LENGTHS, ILL_CONDITIONED_GUESS, ILL_CONDITIONED_ENCODERS)
    gradient_only = ForwardKinematics(robot, cost_tolerance=0.0).solve(*args)
    assert not gradient_only.converged and "gradient" in gradient_only.reason
    res = ForwardKinematics(robot).solve(*args)
    assert res.converged, res.reason
    sv = np.linalg.svd(robot.cable_jacobian(res.q)[:, robot.cable_driven_coordinates], compute_uv=False)
    assert sv[0] / sv[-1] > 100  # it is the ill-conditioned case
    # many more iterations move the estimate by less than 1 % of the noise's effect along the
    # weak direction, σ / σ_min ≈ 2e-2
    noise_effect = 1e-4 / sv[-1]
    long = ForwardKinematics(robot, max_iterations=500).solve(*args)
    assert np.abs(long.q - res.q).max() < 0.01 * noise_effect
    assert res.residual == pytest.approx(long.residual, rel=1e-5)


def test_exact_lengths_still_need_the_gradient_test(robots):
    """With consistent lengths the cost test never fires early: stopping after one step fails."""
    robot = robots["spiderarm"]
    fk = ForwardKinematics(robot, max_iterations=1)
    q_true = robot.q_initial.copy()
    q_true[robot.cable_driven_coordinates] += 0.05
    res = fk.solve(robot.cable_lengths(q_true), robot.q_initial)
    assert not res.converged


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
