"""The null-space damping / posture term: its math alone, its place in the QP, and in a tick."""

import numpy as np
import pytest

from drake_cable.config.controller import ControllerSettings, ManipulabilitySettings, NullSpaceSettings
from drake_cable.config.scenario import theta_vector
from drake_cable.control.diagnostics import OK
from drake_cable.control.null_space import (
    NullSpaceCost,
    NullSpaceDamping,
    held_mode_gains,
    null_space_projector,
    posture_acceleration,
)
from drake_cable.control.qp import ReactiveQP
from drake_cable.control.reactive import ReactiveLaw
from drake_cable.control.tracking import weighted_pseudoinverse
from drake_cable.model.statics import held_actuation_jacobian, minimum_norm_actuation

RNG = np.random.default_rng(7)


def test_the_projector_spans_the_null_space_of_J():
    J = RNG.normal(size=(3, 7))
    N = null_space_projector(J, np.ones(7))
    np.testing.assert_allclose(J @ N, 0.0, atol=1e-12)  # N maps into null(J)
    np.testing.assert_allclose(N @ N, N, atol=1e-12)  # a projector
    np.testing.assert_allclose(N, N.T, atol=1e-12)  # orthogonal with W_q = I
    assert np.linalg.matrix_rank(N) == 4
    w_inv = RNG.uniform(0.5, 2.0, 7)
    Nw = null_space_projector(J, w_inv)
    np.testing.assert_allclose(J @ Nw, 0.0, atol=1e-12)
    np.testing.assert_allclose(Nw @ Nw, Nw, atol=1e-12)  # oblique, still a projector


def test_a_singular_direction_joins_the_null_space():
    J = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # lost its second row
    N = null_space_projector(J, np.ones(3))
    np.testing.assert_allclose(N, np.diag([0.0, 1.0, 1.0]), atol=1e-12)


def test_the_damped_projector_takes_over_the_weak_direction_smoothly():
    J = np.array([[1.0, 0.0, 0.0], [0.0, 1e-4, 0.0]])  # nearly singular in q2
    exact = null_space_projector(J, np.ones(3))
    damped = null_space_projector(J, np.ones(3), 0.05)
    assert exact[1, 1] < 1e-6  # the exact projector leaves q2 to the (huge-gain) task
    lam2 = 0.05**2 * (1.0 + 1e-8) / 2
    assert damped[1, 1] == pytest.approx(lam2 / (1e-8 + lam2), rel=1e-9)  # λ²/(σ² + λ²) ≈ 1
    assert damped[0, 0] == pytest.approx(lam2 / (1.0 + lam2), rel=1e-9)


def test_the_posture_acceleration():
    q, v, qp = np.array([0.1, -0.2]), np.array([0.5, 1.0]), np.array([0.0, 0.1])
    T = 0.01
    got = posture_acceleration(q, v, qp, damping=1.8, stiffness=0.2, period=T)
    np.testing.assert_allclose(got, -(1.8 / T) * v - (0.2 / T**2) * (q - qp))
    # κ_d = 1 alone removes the whole velocity in one tick: v + T q̈ = 0
    np.testing.assert_allclose(v + T * posture_acceleration(q, v, q, 1.0, 0.0, T), 0.0, atol=1e-15)


def test_the_cost_terms_hessian_and_gradient():
    N = null_space_projector(RNG.normal(size=(2, 5)), np.ones(5))
    target = RNG.normal(size=5)
    cost = NullSpaceCost("null_space", 3.0, N, target)
    H = cost.hessian()
    np.testing.assert_allclose(H, 3.0 * N.T @ N)
    np.testing.assert_allclose(cost.gradient(), -3.0 * N.T @ N @ target)
    # ½ qᵀHq + gᵀq equals γ‖N(q − target)‖²/2 up to a constant: compare two points
    q1, q2 = RNG.normal(size=5), RNG.normal(size=5)

    def quad(q):
        return 0.5 * q @ H @ q + cost.gradient() @ q

    def direct(q):
        return 0.5 * 3.0 * np.sum((N @ (q - target)) ** 2)

    assert quad(q1) - quad(q2) == pytest.approx(direct(q1) - direct(q2), rel=1e-10)


def test_the_unconstrained_optimum_leaves_the_task_alone():
    """min ‖q̈ − q̈_T‖² + γ‖N(q̈ − q̈_P)‖²: J q̈ = J q̈_T, N q̈ = (N q̈_T + γ N q̈_P)/(1 + γ)."""
    J = RNG.normal(size=(3, 6))
    N = null_space_projector(J, np.ones(6))
    qdd_T, qdd_P, gamma = RNG.normal(size=6), RNG.normal(size=6), 10.0
    H = np.eye(6) + gamma * N.T @ N
    qdd = np.linalg.solve(H, qdd_T + gamma * N.T @ N @ qdd_P)
    np.testing.assert_allclose(J @ qdd, J @ qdd_T, atol=1e-12)
    np.testing.assert_allclose(N @ qdd, (N @ qdd_T + gamma * N @ qdd_P) / (1 + gamma), atol=1e-12)


def test_the_qp_gets_the_term_and_forgets_it():
    qp = ReactiveQP(3, 2, 0)
    data = dict(
        M=np.eye(3),
        B=np.ones((3, 2)),
        C=np.zeros(3),
        G=np.zeros(3),
        a_min=np.zeros(2),
        a_max=np.ones(2),
        qdd_T=np.array([1.0, 2.0, 3.0]),
        qdd_A=np.zeros(3),
        alpha=1e-6,
        beta=0.5,
        W_a=np.ones(2),
        hard_rows=[],
    )
    qp.update(**data)
    H0, c0 = qp.H.copy(), qp.c.copy()
    N = null_space_projector(np.array([[1.0, 1.0, 0.0]]), np.ones(3))
    cost = NullSpaceCost("null_space", 2.0, N, np.array([0.0, 0.0, -4.0]))
    qp.update(**data, costs=[cost])
    np.testing.assert_allclose(qp.H[:3, :3], 1.5 * np.eye(3) + 2.0 * N.T @ N)
    np.testing.assert_allclose(qp.c[:3], c0[:3] + cost.gradient())
    qp.update(**data)  # without the term: exactly the paper's matrices again
    assert np.array_equal(qp.H, H0) and np.array_equal(qp.c, c0)


def test_settings_are_checked():
    assert NullSpaceSettings().problems() == []
    bad = NullSpaceSettings(weight=-1.0, damping=float("nan"), posture=[])
    names = [name for name, _ in bad.problems()]
    assert names == ["weight", "damping", "posture"]
    wrong = ControllerSettings(null_space=NullSpaceSettings(stiffness=-0.1), pseudoinverse_damping=-1.0)
    assert {"null_space.stiffness", "pseudoinverse_damping"} <= {n for n, _ in wrong.problems()}


def _bmarm_law(robots, weight, **null_space):
    settings = ControllerSettings(
        kp=[200],
        kd=[28],
        manipulability=ManipulabilitySettings(enabled=False),
        null_space=NullSpaceSettings(weight=weight, **null_space),
    )
    return ReactiveLaw(robots["bmarm"], settings, posture=robots["bmarm"].q_initial)


def test_weight_zero_is_the_papers_tick_bit_for_bit(robots):
    robot = robots["bmarm"]
    plain = ReactiveLaw(robot, ControllerSettings(kp=[200], kd=[28]))
    off = ReactiveLaw(
        robot, ControllerSettings(kp=[200], kd=[28], null_space=NullSpaceSettings(stiffness=0.3))
    )
    assert off.costs == []
    q, v = robot.q_initial + 0.02, np.full(robot.n, 0.1)
    x = robot.operational_coordinates(q)
    ref = np.concatenate([x + 0.003, np.zeros(6)])
    theta = theta_vector(np.zeros(robot.n), 1e-6, 0.0)
    a, b = plain.step(q, v, ref, theta), off.step(q, v, ref, theta)
    assert np.array_equal(a.a, b.a) and np.array_equal(a.qdd, b.qdd)


def test_in_a_tick_the_term_damps_the_self_motion_and_not_the_task(robots):
    robot = robots["bmarm"]  # n = 4, r = 3: a one-dimensional self-motion
    theta = theta_vector(np.zeros(robot.n), 1e-6, 0.0)
    q = robot.q_initial.copy()
    terms = robot.tick_terms(q, np.zeros(robot.n))
    N = null_space_projector(terms.J, np.ones(robot.n))
    v = N @ np.array([0.3, -0.2, 0.5, 0.1])  # a pure self-motion velocity
    ref = np.concatenate([robot.operational_coordinates(q), np.zeros(6)])
    off = _bmarm_law(robots, 0.0).step(q, v, ref, theta)
    law = _bmarm_law(robots, 10.0, damping=1.0, stiffness=0.0)
    on = law.step(q, v, ref, theta)
    assert off.status == OK and on.status == OK
    J = robot.tick_terms(q, v).J
    np.testing.assert_allclose(J @ on.qdd, J @ off.qdd, atol=1e-6)  # the task is unchanged
    target = -v / law.period  # κ_d = 1: remove v in one tick
    expected = (N @ off.qdd + 10.0 * N @ target) / 11.0
    np.testing.assert_allclose(N @ on.qdd, expected, rtol=1e-5, atol=1e-6)
    assert np.linalg.norm(N @ (v + law.period * on.qdd)) < 0.1 * np.linalg.norm(v)


def test_the_posture_is_the_start_pose_unless_given(robots):
    robot = robots["bmarm"]
    term = NullSpaceDamping(robot, NullSpaceSettings(weight=1.0), 0.01, np.ones(4), posture=[0.1, 0, 0, 0])
    np.testing.assert_array_equal(term.posture, [0.1, 0, 0, 0])
    given = NullSpaceDamping(
        robot, NullSpaceSettings(weight=1.0, posture=[0, 0.2, 0, 0]), 0.01, np.ones(4), None
    )
    np.testing.assert_array_equal(given.posture, [0, 0.2, 0, 0])
    with pytest.raises(ValueError, match="null_space.posture: expected 4"):
        NullSpaceDamping(robot, NullSpaceSettings(weight=1.0, posture=[0.0]), 0.01, np.ones(4), None)


def test_the_weighted_pseudoinverse_damping_zero_is_exact():
    J = RNG.normal(size=(3, 5))
    w = RNG.uniform(0.5, 2, 5)
    assert np.array_equal(weighted_pseudoinverse(J, w, 0.0), weighted_pseudoinverse(J, w))


def _held_tick(lam: float, period: float, kd: float, kp: float) -> np.ndarray:
    """The exact per-tick closed loop of d̈ = λ(d − d_k) + u, u = −k_d ḋ_k − k_p d_k held over the
    tick (an independent exponential of the continuous system, not the module's closed forms)."""
    from scipy.linalg import expm

    E = expm(np.array([[0.0, 1.0, 0.0], [lam, 0.0, 1.0], [0.0, 0.0, 0.0]]) * period)
    F = np.array([[1.0, E[0, 1]], [0.0, E[1, 1]]])
    G = np.array([E[0, 2], E[1, 2]])
    return F - np.outer(G, [kp, kd])


def test_held_mode_gains_are_the_free_mass_gains_without_passive_modes():
    K_d, K_p = held_mode_gains(np.zeros((3, 3)), 0.01, 1.0, 0.2)
    np.testing.assert_allclose(K_d, 100.0 * np.eye(3), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(K_p, 2000.0 * np.eye(3), rtol=1e-9, atol=1e-9)


def test_held_mode_gains_give_every_mode_the_free_mass_closed_loop():
    T, kd, kp = 0.01, 1.0, 0.2
    free = np.sort(np.abs(np.linalg.eigvals(_held_tick(0.0, T, kd / T, kp / T**2))))
    lams = np.array([(2.3 / T) ** 2, (0.7 / T) ** 2, 0.0, -((0.9 / T) ** 2)])  # ωT 2.3, 0.7, 0, 0.9 rad
    S = RNG.normal(size=(4, 4)) + 3.0 * np.eye(4)
    A = S @ np.diag(lams) @ np.linalg.inv(S)  # modes that are not the joints
    K_d, K_p = held_mode_gains(A, T, kd, kp)
    Si = np.linalg.inv(S)
    for i, lam in enumerate(lams):
        kd_i, kp_i = (Si @ K_d @ S)[i, i], (Si @ K_p @ S)[i, i]
        poles = np.sort(np.abs(np.linalg.eigvals(_held_tick(lam, T, kd_i, kp_i))))
        np.testing.assert_allclose(poles, free, atol=1e-6)
    np.testing.assert_allclose(Si @ K_d @ S, np.diag(np.diag(Si @ K_d @ S)), atol=1e-6 * np.abs(K_d).max())
    # the free-mass gains do not hold the fast growing mode: it grows every tick
    assert max(abs(np.linalg.eigvals(_held_tick(lams[0], T, kd / T, kp / T**2)))) > 1.5


def test_held_modes_in_a_term_are_computed_at_each_ticks_pose(robots):
    robot = robots["bmarm"]
    settings = NullSpaceSettings(weight=10.0, damping=1.0, stiffness=0.2, held_modes=True)
    term = NullSpaceDamping(robot, settings, 0.01, np.ones(4), posture=None)
    a0 = minimum_norm_actuation(robot, robot.q_initial)
    expected = held_mode_gains(held_actuation_jacobian(robot, robot.q_initial, a0), 0.01, 1.0, 0.2)
    np.testing.assert_array_equal(term.gains[0], expected[0])
    q, v = robot.q_initial + 0.01, np.full(4, 0.05)
    terms = robot.tick_terms(q, v)
    cost = term.evaluate(terms)  # linearised again at the tick's pose
    a1 = minimum_norm_actuation(robot, q)
    K_d, K_p = held_mode_gains(held_actuation_jacobian(robot, q, a1), 0.01, 1.0, 0.2)
    assert not np.allclose(K_p, expected[1])
    np.testing.assert_allclose(cost.target, -(11.0 / 10.0) * (K_d @ v + K_p @ (q - robot.q_initial)))
    plain = NullSpaceDamping(robot, NullSpaceSettings(weight=10.0, stiffness=0.2), 0.01, np.ones(4), None)
    assert plain.gains is None
    np.testing.assert_array_equal(
        plain.evaluate(terms).target, posture_acceleration(q, v, robot.q_initial, 1.0, 0.2, 0.01)
    )


def test_posture_path_settings_are_checked():
    good = NullSpaceSettings(weight=1.0, posture_path=[[0.0, 0, 0], [1.0, 0.1, 0.2]])
    assert good.problems() == []
    cases = {
        "times must increase strictly": [[0.0, 0, 0], [0.0, 0.1, 0.2]],
        "row 1: expected [t, q_1, ..., q_n] like row 0 (3 values), got 2": [[0.0, 0, 0], [1.0, 0.1]],
        "must be a non-empty list": [],
        "row 0: entry 1": [[0.0, float("nan"), 0]],
    }
    for reason, rows in cases.items():
        problems = NullSpaceSettings(weight=1.0, posture_path=rows).problems()
        assert [name for name, _ in problems] == ["posture_path"], rows
        assert reason in problems[0][1]
    both = NullSpaceSettings(weight=1.0, posture=[0, 0], posture_path=[[0.0, 0, 0]]).problems()
    assert both == [("posture_path", "give posture or posture_path, not both")]


def test_a_posture_path_is_followed_linearly_with_its_rate(robots):
    robot = robots["bmarm"]
    rows = [[0.0, 0, 0, 0, 0], [1.0, 0.1, 0, 0, -0.2], [3.0, 0.1, 0.4, 0, -0.2]]
    term = NullSpaceDamping(robot, NullSpaceSettings(weight=1.0, posture_path=rows), 0.01, np.ones(4), None)
    np.testing.assert_array_equal(term.posture, [0, 0, 0, 0])  # the first row: the held-mode pose
    for t, q_P, v_P in [
        (-1.0, [0, 0, 0, 0], [0, 0, 0, 0]),
        (0.5, [0.05, 0, 0, -0.1], [0.1, 0, 0, -0.2]),
        (2.0, [0.1, 0.2, 0, -0.2], [0, 0.2, 0, 0]),
        (9.0, [0.1, 0.4, 0, -0.2], [0, 0, 0, 0]),
    ]:
        got_q, got_v = term.posture_at(t)
        np.testing.assert_allclose(got_q, q_P, atol=1e-15)
        np.testing.assert_allclose(got_v, v_P, atol=1e-15)
    q, v = robot.q_initial + 0.03, np.full(4, 0.2)
    terms = robot.tick_terms(q, v)
    got = term.evaluate(terms, 0.5).target
    expected = posture_acceleration(q, v - np.array([0.1, 0, 0, -0.2]), [0.05, 0, 0, -0.1], 1.0, 0.0, 0.01)
    np.testing.assert_allclose(got, expected, rtol=1e-14)
    with pytest.raises(ValueError, match=r"null_space.posture_path: expected rows \[t, q_1, ..., q_4\]"):
        NullSpaceDamping(
            robot, NullSpaceSettings(weight=1.0, posture_path=[[0.0, 1.0]]), 0.01, np.ones(4), None
        )


def test_a_constant_posture_path_is_the_fixed_posture_bit_for_bit(robots):
    robot = robots["bmarm"]
    q0 = robot.q_initial
    rows = [[0.0, *q0], [5.0, *q0]]
    fixed = _bmarm_law(robots, 10.0, stiffness=0.2)
    moving = _bmarm_law(robots, 10.0, stiffness=0.2, posture_path=rows)
    q, v = q0 + 0.02, np.full(robot.n, 0.1)
    ref = np.concatenate([robot.operational_coordinates(q) + 0.002, np.zeros(6)])
    theta = theta_vector(np.zeros(robot.n), 1e-6, 0.0)
    a, b = fixed.step(q, v, ref, theta), moving.step(q, v, ref, theta, 2.5)
    assert a.status == OK and np.array_equal(a.a, b.a) and np.array_equal(a.qdd, b.qdd)
