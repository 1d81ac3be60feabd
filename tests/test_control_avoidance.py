"""Avoidance functions: values at the paper robots' start poses, gradients against central
differences, the segment distance, and the slots stacked into q̈_A and hard rows."""

import numpy as np
import pytest

from drake_cable.config.controller import InterferenceSettings, JointLimitSettings, ManipulabilitySettings
from drake_cable.control.avoidance import AvoidanceSlots
from drake_cable.control.diagnostics import ControllerDiagnostics, new_diagnostics
from drake_cable.control.interference import InterferenceAvoidance
from drake_cable.control.joint_limits import JointLimitAvoidance
from drake_cable.control.manipulability import ManipulabilityAvoidance
from drake_cable.kernels.avoidance import avoiding_acceleration, sigmoid_weight, stack_avoidance
from drake_cable.kernels.segments import segment_distance, segment_distances

UR3_LINKS = ["shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"]


def brute_force_distance(P0, P1, Q0, Q1, samples=801):
    s = np.linspace(0, 1, samples)
    A = P0 + s[:, None] * (P1 - P0)
    B = Q0 + s[:, None] * (Q1 - Q0)
    return np.min(np.linalg.norm(A[:, None] - B[None], axis=2))


def test_segment_distance_against_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(60):
        P0, P1, Q0, Q1 = rng.uniform(-1, 1, (4, 3))
        if rng.random() < 0.2:
            Q1 = Q0.copy()  # a point
        if rng.random() < 0.1:
            Q1 = Q0 + (P1 - P0) * 0.5  # parallel
        d, s, t = segment_distance(P0, P1, Q0, Q1)
        assert 0 <= s <= 1 and 0 <= t <= 1
        np.testing.assert_allclose(np.linalg.norm(P0 + s * (P1 - P0) - Q0 - t * (Q1 - Q0)), d, atol=1e-12)
        assert d <= brute_force_distance(P0, P1, Q0, Q1) + 1e-12
        assert d >= brute_force_distance(P0, P1, Q0, Q1) - 5e-3


def test_segment_distances_vectorised_equals_single():
    rng = np.random.default_rng(1)
    P0, P1, Q0, Q1 = rng.uniform(-1, 1, (4, 10, 3))
    d, _, _ = segment_distances(P0, P1, Q0, Q1)
    for i in range(10):
        assert d[i] == pytest.approx(segment_distance(P0[i], P1[i], Q0[i], Q1[i])[0])


def terms_at(robot, q, v=None):
    return robot.tick_terms(q, np.zeros(robot.n) if v is None else v)


@pytest.mark.parametrize(
    "name, q, expected",
    [
        ("bmarm", [0.18, 0, 0, -0.45], 0.026),
        ("bmarm", [0.18, 0.2, 0, -0.45], 0.024),
        ("bmarm", [0.08, 0, 0, -0.2], 0.044),
        ("spiderarm", None, 0.026),
        ("fastkit_planar", None, 0.004),
    ],
)
def test_unilateral_dexterity_at_reference_poses(robots, name, q, expected):
    robot = robots[name]
    q = robot.q_initial if q is None else np.array(q)
    f = ManipulabilityAvoidance(robot, ManipulabilitySettings(), 0.01)
    assert f.value(robot.cable_jacobian(q)) == pytest.approx(expected, abs=6e-4)


def central_gradient(h_of_q, q, step=1e-6):
    return np.array([(h_of_q(q + step * e) - h_of_q(q - step * e)) / (2 * step) for e in np.eye(len(q))])


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_manipulability_gradient_matches_central_differences(robots, name):
    robot = robots[name]
    f = ManipulabilityAvoidance(robot, ManipulabilitySettings(), 0.01)
    rng = np.random.default_rng(2)
    q = robot.q_initial + 0.03 * rng.uniform(-1, 1, robot.n)
    result = f.evaluate(terms_at(robot, q))
    fd = central_gradient(lambda qq: f.value(robot.cable_jacobian(qq)), q)
    np.testing.assert_allclose(result.gradient, fd, atol=1e-8 * max(1.0, np.abs(fd).max()))
    assert np.abs(fd).max() > 1e-4
    # the private context is left at q
    np.testing.assert_allclose(robot.cable_lengths(q), terms_at(robot, q).lengths)


def test_manipulability_skips_only_rows_that_are_exactly_zero(robots):
    """∇K is computed for the joints on some cable's path only (SpiderArm: 6 of 12); computing
    every row gives the same ∇K bit for bit, the skipped rows exactly 0."""
    from numba import njit

    from drake_cable.kernels.avoidance import dexterity_and_gradient
    from drake_cable.kernels.cable_derivatives import cable_jacobian_derivative_columns

    @njit
    def every_row(md, tb, rows):
        L = tb.L
        dL = cable_jacobian_derivative_columns(
            tb.P, tb.Jp, md.point_kind, md.point_group, md.slot_next, md.slot_F, md.slot_axis,
            md.slot_radius, md.group_on_path, tb.joint_axes, md.revolute, md.ancestor_or_self,
            md.seg_start, md.seg_end, md.seg_cable, L.shape[0], md.columns, rows,
        )  # fmt: skip
        return dexterity_and_gradient(np.ascontiguousarray(L[:, md.columns]), dL, rows)

    robot = robots["spiderarm"]
    f = ManipulabilityAvoidance(robot, ManipulabilitySettings(), 0.01)
    on_path = np.asarray(robot.cable_tables.kernel.group_on_path).any(axis=0)
    assert on_path.sum() == 6 and robot.n == 12
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = robot.q_initial + 0.3 * rng.uniform(-1, 1, robot.n)
        terms = terms_at(robot, q)
        result = f.evaluate(terms)
        K, grad = every_row(f.kernel_data, terms.buffers, np.arange(robot.n))
        assert K == result.h
        np.testing.assert_array_equal(grad, result.gradient)
        assert np.all(grad[~on_path] == 0.0) and np.any(grad[on_path] != 0.0)


def interference_for(robot, name):
    if name == "spiderarm":
        return InterferenceAvoidance(robot, InterferenceSettings(enabled=True, cable_bodies=UR3_LINKS), 0.01)
    return InterferenceAvoidance(
        robot,
        InterferenceSettings(enabled=True, body_pairs=[["platform", "base_1"], ["platform", "base_2"]]),
        0.005,
    )


@pytest.mark.parametrize("name", ["spiderarm", "fastkit_planar"])
def test_interference_gradient_matches_central_differences(robots, name):
    robot = robots[name]
    f = interference_for(robot, name)
    rng = np.random.default_rng(3)
    q = robot.q_initial + 0.05 * rng.uniform(-1, 1, robot.n)
    result = f.evaluate(terms_at(robot, q))

    def delta(qq):
        t = terms_at(robot, qq)
        return f.distances(t.cable_segments, t.link_segments)[0][result.detail["pair"]]

    fd = central_gradient(delta, q)
    np.testing.assert_allclose(result.gradient, fd, atol=1e-6)
    assert np.abs(fd).max() > 1e-2


def test_interference_pairs_and_start_distance(robots):
    robot = robots["spiderarm"]
    f = interference_for(robot, "spiderarm")
    assert f.n_pairs == 48
    result = f.evaluate(terms_at(robot, robot.q_initial))
    assert result.h == pytest.approx(0.258, abs=1e-3)
    assert f.pair_label(result.detail["pair"]).startswith("cable ")
    fastkit = interference_for(robots["fastkit_planar"], "fastkit_planar")
    assert fastkit.evaluate(
        terms_at(robots["fastkit_planar"], robots["fastkit_planar"].q_initial)
    ).h == pytest.approx(1.5)


def test_interference_gradient_through_a_pulley_leaving_point(branching):
    """The branching test robot's 'pulley' cable starts at a moving leaving point A(q)."""
    f = InterferenceAvoidance(branching, InterferenceSettings(enabled=True, cable_bodies=["hub"]), 0.01)
    q = branching.q_initial
    t = terms_at(branching, q)
    pulley_segment = int(np.flatnonzero(branching.cable_tables.segment_cable == 2)[0])
    pair = int(np.flatnonzero(f._cable_seg == pulley_segment)[0])
    d, s, tt = f.distances(t.cable_segments, t.link_segments)
    grad = f._gradient(t, pair, float(s[pair]), float(tt[pair]))

    def delta(qq):
        tq = terms_at(branching, qq)
        return f.distances(tq.cable_segments, tq.link_segments)[0][pair]

    np.testing.assert_allclose(grad, central_gradient(delta, q), atol=1e-6)


def test_joint_limit_margin_and_gradient(robots):
    robot = robots["bmarm"]
    f = JointLimitAvoidance(robot, JointLimitSettings(enabled=True, buffer=0.1), 0.01)
    q = np.array([0.18, 0.2, 0.0, -0.95])
    result = f.evaluate(terms_at(robot, q))
    assert result.h == pytest.approx(0.05)
    fd = central_gradient(lambda qq: f.margin(qq)[0], q)
    np.testing.assert_allclose(result.gradient, fd, atol=1e-9)
    assert result.weight > 0.9  # inside the buffer
    assert not result.hard_active  # 0.05 > hard_limit + hard_band = 0.02
    near = f.evaluate(terms_at(robot, np.array([0.18, 0.2, 0.0, -0.99])))
    assert near.hard_active and near.h == pytest.approx(0.01)
    far = f.evaluate(terms_at(robot, robot.q_initial))
    assert far.weight < 1e-10


class _Term:
    """A stand-in avoidance function for the slots (its diagnostics entries only)."""

    def __init__(self, h_field, weight_field=None):
        self.name, self.diagnostic_h, self.diagnostic_weight, self.detail_key = (
            "t",
            h_field,
            weight_field,
            None,
        )


def _slots(weights, qdds, grads=None, hard=None, epsilon=None):
    terms = [_Term("delta_min", "interference_weight"), _Term("manipulability")][: len(weights)]
    slots = AvoidanceSlots(terms, len(qdds[0]))
    slots.weight[:] = weights
    slots.qdd[:] = qdds
    slots.h[:] = [0.3, 0.7][: len(weights)]
    if grads is not None:
        slots.grad[:] = grads
    if hard is not None:
        slots.hard[:] = hard
    if epsilon is not None:
        slots.epsilon[:] = epsilon
    return slots


def _stack(slots, v, caspr=False, period=0.01):
    n = len(v)
    hard_A, hard_lower, qdd_A = np.zeros((2, n)), np.zeros(2), np.zeros(n)
    diag = new_diagnostics()
    v = np.asarray(v, dtype=float)
    k = stack_avoidance(slots.bundle, len(slots.h), v, period, caspr, hard_A, hard_lower, qdd_A, diag)
    return k, hard_A[:k], hard_lower[:k], qdd_A, ControllerDiagnostics(diag)


def test_sigmoid_weight_and_combination():
    assert sigmoid_weight(0.2, 0.2, 200.0) == pytest.approx(0.5)
    assert sigmoid_weight(0.18, 0.2, 200.0) == pytest.approx(1 / (1 + np.exp(-4)))
    assert sigmoid_weight(10.0, 0.2, 200.0) == 0.0
    slots = _slots([1.0, 0.5], [[1.0, 2.0], [2.0, -2.0]])
    k, _, _, qdd_A, diag = _stack(slots, [0.0, 0.0])
    assert k == 0
    np.testing.assert_allclose(qdd_A, [2.0, 1.0])
    assert (diag.delta_min, diag.interference_weight, diag.manipulability) == (0.3, 1.0, 0.7)
    np.testing.assert_allclose(_stack(slots, [0.0, 0.0], caspr=True)[3], [1.0, 0.5])  # CASPR divides by n
    assert not np.any(_stack(_slots([0.0], [[5.0, 5.0]]), [0.0, 0.0])[3])  # weight 0: nothing


def test_hard_rows_are_stacked_in_slot_order_where_imposed_with_a_gradient():
    v = np.array([0.5, -1.0, 2.0])
    grads = [[1.0, 2.0, 0.0], [0.0, -1.0, 3.0]]
    slots = _slots([0.0, 1.0], [[0.0] * 3, [0.0] * 3], grads=grads, hard=[True, True], epsilon=[0.1, 0.2])
    k, rows, lower, _, _ = _stack(slots, v)
    assert k == 2
    np.testing.assert_array_equal(rows, 0.01 * np.array(grads))
    np.testing.assert_array_equal(lower, [0.1 - np.array(grads[0]) @ v, 0.2 - np.array(grads[1]) @ v])
    slots.hard[0] = False  # not imposed: the second slot's row comes first
    k, rows, lower, _, _ = _stack(slots, v)
    assert k == 1 and np.array_equal(rows[0], 0.01 * np.array(grads[1]))
    slots.grad[1] = 0.0  # imposed, but ∇h = 0 gives no row
    assert _stack(slots, v)[0] == 0
    slots.grad[1, 0] = np.nan  # NaN is not zero (as np.any): the row is there, and NaN
    k, rows, lower, _, _ = _stack(slots, v)
    assert k == 1 and np.isnan(lower[0])


def test_avoiding_acceleration_forms():
    grad, v = np.array([1.0, -2.0]), np.array([0.5, 0.5])
    # paper: (k1 ∇h − q̇)/T_s; CASPR: k1 (∇h − q̇)/T_s
    np.testing.assert_allclose(avoiding_acceleration(grad, v, 10.0, 0.01, False), [950.0, -2050.0])
    np.testing.assert_allclose(avoiding_acceleration(grad, v, 10.0, 0.01, True), [500.0, -2500.0])
    np.testing.assert_allclose(
        avoiding_acceleration(grad, v, 1.0, 0.01, True), avoiding_acceleration(grad, v, 1.0, 0.01, False)
    )


def test_each_function_gives_the_dispatcher_s_result_on_any_workspace(robots):
    """The avoidance functions call their kernels through compiled entry points bound to the
    workspace they are evaluated on; a second workspace rebinds them, and every result is the
    dispatcher's bit for bit."""
    from drake_cable.kernels import avoidance as kernels

    robot = robots["spiderarm"]
    man = ManipulabilityAvoidance(robot, ManipulabilitySettings(), 0.01)
    inter = InterferenceAvoidance(robot, InterferenceSettings(enabled=True, cable_bodies=["forearm"]), 0.01)
    limits = JointLimitAvoidance(robot, JointLimitSettings(enabled=True), 0.01)
    rng = np.random.default_rng(3)
    first, second = robot.tick_workspace(), robot.tick_workspace()
    for terms in (first, second, first):
        q = robot.q_initial + 0.05 * rng.uniform(-1, 1, robot.n)
        v = 0.1 * rng.uniform(-1, 1, robot.n)
        robot.update_tick_terms(terms, list(q), v)  # any sequence: copied into the workspace
        assert terms.q is not q and np.array_equal(terms.q, q) and np.array_equal(terms.v, v)
        K, grad, qdd = kernels.manipulability(man.kernel_data, terms.buffers, terms.v, True)
        got = man.evaluate(terms)
        assert got.h == K and np.array_equal(got.gradient, grad) and np.array_equal(got.qdd, qdd)
        h, _, weight, _, grad, qdd = kernels.interference(inter.kernel_data, terms.buffers, terms.v, True)
        got = inter.evaluate(terms)
        assert (got.h, got.weight) == (h, weight) and np.array_equal(got.qdd, qdd)
        h, _, grad, qdd = kernels.joint_limits(
            terms.q, terms.v, limits.coordinates, limits.q_min, limits.q_max, 1.0, 0.01, False
        )
        got = limits.evaluate(terms)
        assert got.h == h and np.array_equal(got.gradient, grad) and np.array_equal(got.qdd, qdd)
    assert man._into.bound[0] is first.buffers  # rebound to the workspace of the last call
