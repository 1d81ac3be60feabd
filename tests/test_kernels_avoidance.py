"""The avoidance kernels' hand-written loops against the numpy (BLAS) products they replaced:
∇K of the manipulability term and ∇δ of the closest pair, ≤ 1e-12 relative to the largest
entry, at random states of the three paper robots (the same comparison on recorded states of
the scenarios is in /work/notes/loops.md)."""

import math

import numpy as np
import pytest
from numba import njit

from drake_cable.config.controller import ManipulabilitySettings
from drake_cable.control.manipulability import ManipulabilityAvoidance
from drake_cable.kernels import avoidance
from drake_cable.kernels.cable_derivatives import cable_jacobian_derivative_columns
from drake_cable.kernels.cables import BODY_POINT, WORLD_POINT
from drake_cable.kernels.kinematics import point_jacobian
from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian
from tests.loop_checks import RTOL, assert_close
from tests.test_control_avoidance import interference_for


@njit
def dexterity_and_gradient_blas(L_c, dL_c, rows):
    """The reference: K and ∇K with numpy products (the kernel before the loops)."""
    m, c = L_c.shape
    grad = np.zeros(dL_c.shape[0])
    U, sv, Vt = np.linalg.svd(L_c, full_matrices=False)
    if not sv[0] > 0.0 or sv[-1] <= 1e-12 * sv[0]:
        return 0.0, grad
    ones = np.ones(m)
    n = ones - U @ (U.T @ ones)
    norm = math.sqrt(np.sum(n * n))
    nh = n / norm
    i_star = np.argmin(nh)
    eta = nh[i_star]
    g = eta / math.sqrt(eta * eta + 1.0)
    dg = 1.0 / (eta * eta + 1.0) ** 1.5
    ratio = sv[-1] / sv[0]
    scale = math.sqrt(m + 1)
    y = Vt.T @ ((U.T @ ones) / sv)
    W = U / sv
    u1, v1 = U[:, 0].copy(), Vt[0].copy()
    uc, vc = U[:, -1].copy(), Vt[-1].copy()
    for j in rows:
        dL = dL_c[j]
        d_max = u1 @ (dL @ v1)
        d_min = uc @ (dL @ vc)
        a = dL @ y
        a = a - U @ (U.T @ a)
        b = W @ (Vt @ (dL.T @ n))
        dn = -(a + b)
        dnh = (dn - nh * (nh @ dn)) / norm
        d_ratio = d_min / sv[0] - sv[-1] * d_max / (sv[0] * sv[0])
        grad[j] = scale * (d_ratio * g + ratio * dg * dnh[i_star])
    return ratio * scale * g, grad


@njit
def manipulability_inputs(md, tb):
    """(L_c, ∂L_c/∂q, rows) as the manipulability kernel builds them."""
    L = tb.L
    dL = cable_jacobian_derivative_columns(
        tb.P, tb.Jp, md.point_kind, md.point_group, md.slot_next, md.slot_F, md.slot_axis,
        md.slot_radius, md.group_on_path, tb.joint_axes, md.revolute, md.ancestor_or_self,
        md.seg_start, md.seg_end, md.seg_cable, L.shape[0], md.columns, md.rows,
    )  # fmt: skip
    return np.ascontiguousarray(L[:, md.columns]), dL, md.rows


@njit
def attachment_jacobian_blas(index, tb, st):
    """The reference: an attachment point's Jacobian with the pulley product (∂A/∂B) J_B by @."""
    kind = st.point_kind[index]
    if kind == BODY_POINT:
        return tb.Jp[index].copy()
    if kind == WORLD_POINT:
        return np.zeros((3, tb.Jp.shape[2]))
    nxt = st.slot_next[index]
    dA = pulley_exit_jacobian(st.slot_F[index], st.slot_axis[index], st.slot_radius[index], tb.P[nxt])
    return dA @ np.ascontiguousarray(tb.Jp[nxt])


@njit
def link_point_jacobian_blas(seg, joint, tb, st, t):
    on_path = st.ancestor_or_self[:, joint]
    J0 = point_jacobian(seg[0].copy(), tb.joint_axes, tb.joint_points, st.revolute, on_path)
    J1 = point_jacobian(seg[1].copy(), tb.joint_axes, tb.joint_points, st.revolute, on_path)
    return (1.0 - t) * J0 + t * J1


@njit
def pair_gradient_blas(st, tb, index, s, t):
    """The reference: ∇δ = n̂ᵀ (J_p − J_q) with numpy products."""
    nc = st.cable_seg.shape[0]
    if index < nc:
        seg = st.cable_seg[index]
        P = tb.cable_segments[seg]
        J0 = attachment_jacobian_blas(st.seg_start[seg], tb, st)
        J1 = attachment_jacobian_blas(st.seg_end[seg], tb, st)
        Jp = (1.0 - s) * J0 + s * J1
        link = st.cable_link[index]
    else:
        i = index - nc
        P = tb.link_segments[st.pair_a[i]]
        Jp = link_point_jacobian_blas(P, st.segment_joint[st.pair_a[i]], tb, st, s)
        link = st.pair_b[i]
    Q = tb.link_segments[link]
    Jq = link_point_jacobian_blas(Q, st.segment_joint[link], tb, st, t)
    d = (P[0] + s * (P[1] - P[0])) - (Q[0] + t * (Q[1] - Q[0]))
    return (d / math.sqrt(np.dot(d, d))) @ (Jp - Jq)


@njit
def closest_pair(st, tb):
    """(index, s, t) of the closest pair after the interference kernel ran."""
    i = np.argmin(st.dist)
    return i, st.s[i], st.t[i]


def random_states(robot, count, seed, spread=0.3):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield robot.q_initial + spread * rng.uniform(-1, 1, robot.n), rng.uniform(-1, 1, robot.n)


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_the_manipulability_gradient_loops_equal_the_numpy_products(robots, name):
    robot = robots[name]
    f = ManipulabilityAvoidance(robot, ManipulabilitySettings(), 0.01)
    for q, v in random_states(robot, 25, seed=11):
        terms = robot.tick_terms(q, v)
        K, grad, qdd = avoidance.manipulability(f.kernel_data, terms.buffers, v, True)
        K_ref, grad_ref = dexterity_and_gradient_blas(*manipulability_inputs(f.kernel_data, terms.buffers))
        assert K != 0.0
        assert abs(K - K_ref) <= RTOL * abs(K_ref)
        assert_close(grad, grad_ref)
        np.testing.assert_array_equal(grad == 0.0, grad_ref == 0.0)  # the skipped rows stay 0


@pytest.mark.parametrize("name", ["spiderarm", "fastkit_planar"])
def test_the_pair_gradient_loops_equal_the_numpy_products(robots, name):
    """Every pair (cable × link with pulley and body attachments, link × link), not only the
    closest: the loops replace the pulley product (∂A/∂B) J_B and n̂ᵀ (J_p − J_q)."""
    robot = robots[name]
    f = interference_for(robot, name)
    checked = 0
    for q, v in random_states(robot, 6, seed=12, spread=0.1):
        terms = robot.tick_terms(q, v)
        avoidance.interference(f.kernel_data, terms.buffers, v, True)
        dist, s, t = f.distances(terms.cable_segments, terms.link_segments)
        for index in range(dist.shape[0]):
            if dist[index] < 1e-9:
                continue
            grad = avoidance.pair_gradient(f.kernel_data, terms.buffers, index, s[index], t[index])
            ref = pair_gradient_blas(f.kernel_data, terms.buffers, index, s[index], t[index])
            if np.max(np.abs(ref)) < 1e-9:  # δ does not move with q (rounding noise only)
                assert np.max(np.abs(grad)) < 1e-15
                continue
            assert_close(grad, ref)
            checked += 1
        i, si, ti = closest_pair(f.kernel_data, terms.buffers)
        assert si == s[i] and ti == t[i]
    assert checked >= 12
