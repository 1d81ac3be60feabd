"""Compiled avoidance functions (TCST 2023 §V.C): the unilateral dexterity K and its analytic
gradient, the closest cable-link (or link-link) pair and its distance gradient, and the joint-
limit margin (the math behind :mod:`drake_cable.control.manipulability`,
:mod:`drake_cable.control.interference` and :mod:`drake_cable.control.joint_limits`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drake_cable.kernels.cable_derivatives import cable_jacobian_derivative
from drake_cable.kernels.cables import BODY_POINT, WORLD_POINT
from drake_cable.kernels.kinematics import point_jacobian
from drake_cable.kernels.segments import segment_distances
from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian

# ---------------------------------------------------------------- manipulability


@njit(cache=True)
def unilateral_dexterity(L_c):
    """K(L_c) of the cable Jacobian restricted to the cable-driven coordinates (m, n_c)."""
    m = L_c.shape[0]
    U, sv, _ = np.linalg.svd(L_c, full_matrices=False)
    if not sv[0] > 0.0:
        return 0.0
    rank = 0
    for s in sv:
        if s > 1e-12 * sv[0]:
            rank += 1
    n = np.ones(m)
    for k in range(rank):
        dot = 0.0
        for i in range(m):
            dot += U[i, k]
        for i in range(m):
            n[i] -= U[i, k] * dot
    norm = math.sqrt(np.sum(n * n))
    if norm < 1e-12:
        return 0.0
    eta = np.min(n) / norm
    return sv[-1] / sv[0] * math.sqrt(m + 1) * eta / math.sqrt(eta * eta + 1.0)


@njit(cache=True)
def dexterity_and_gradient(L_c, dL_c):
    """K(L_c) and ∇K from dL_c[j] = ∂L_c/∂q_j (analytic: perturbation of the singular values,
    of the projector P = UUᵀ onto range(L_c), dP = (I − P) dL L⁺ + L⁺ᵀ dLᵀ (I − P), and of
    η = n̂_i* at the minimising entry i*)."""
    m, c = L_c.shape
    nq = dL_c.shape[0]
    grad = np.zeros(nq)
    U, sv, Vt = np.linalg.svd(L_c, full_matrices=False)
    if not sv[0] > 0.0 or sv[-1] <= 1e-12 * sv[0]:
        return 0.0, grad
    ones = np.ones(m)
    n = ones - U @ (U.T @ ones)
    norm = math.sqrt(np.sum(n * n))
    if norm < 1e-12:
        return 0.0, grad
    nh = n / norm
    i_star = np.argmin(nh)
    eta = nh[i_star]
    g = eta / math.sqrt(eta * eta + 1.0)
    dg = 1.0 / (eta * eta + 1.0) ** 1.5
    ratio = sv[-1] / sv[0]
    scale = math.sqrt(m + 1)
    K = ratio * scale * g
    y = Vt.T @ ((U.T @ ones) / sv)  # L⁺ 1
    W = U / sv  # L⁺ᵀ = U Σ⁻¹ Vᵀ, applied as W @ (Vt @ x)
    u1, v1 = U[:, 0].copy(), Vt[0].copy()
    uc, vc = U[:, -1].copy(), Vt[-1].copy()
    for j in range(nq):
        dL = dL_c[j]
        d_max = u1 @ (dL @ v1)
        d_min = uc @ (dL @ vc)
        a = dL @ y
        a = a - U @ (U.T @ a)  # (I − P) dL L⁺ 1
        b = W @ (Vt @ (dL.T @ n))  # L⁺ᵀ dLᵀ (I − P) 1
        dn = -(a + b)
        dnh = (dn - nh * (nh @ dn)) / norm
        d_ratio = d_min / sv[0] - sv[-1] * d_max / (sv[0] * sv[0])
        grad[j] = scale * (d_ratio * g + ratio * dg * dnh[i_star])
    return K, grad


@njit(cache=True)
def dexterity_value(L, columns):
    """K of the full cable Jacobian L (m, n) restricted to ``columns``."""
    return unilateral_dexterity(np.ascontiguousarray(L[:, columns]))


@njit(cache=True)
def dexterity_with_gradient(
    points,
    point_jacobians,
    point_kind,
    point_group,
    slot_next,
    slot_F,
    slot_axis,
    slot_radius,
    group_on_path,
    axes,
    revolute,
    ancestor_or_self,
    seg_start,
    seg_end,
    seg_cable,
    m,
    L,
    columns,
):
    """(K, ∇K (n,)) at a tick: ∂L/∂q (``cable_jacobian_derivative``, same arguments), L and
    ∂L/∂q restricted to ``columns``, then ``dexterity_and_gradient``."""
    D = cable_jacobian_derivative(
        points,
        point_jacobians,
        point_kind,
        point_group,
        slot_next,
        slot_F,
        slot_axis,
        slot_radius,
        group_on_path,
        axes,
        revolute,
        ancestor_or_self,
        seg_start,
        seg_end,
        seg_cable,
        m,
    )
    L_c = np.ascontiguousarray(L[:, columns])
    dL_c = np.ascontiguousarray(D[:, :, columns])
    return dexterity_and_gradient(L_c, dL_c)


# ---------------------------------------------------------------- interference


@njit(cache=True)
def pair_distances(cable_segments, link_segments, cable_seg, cable_link, pair_a, pair_b):
    """(δ, s, t), each (k,), of the pairs: cable segment ``cable_seg[i]`` × link
    ``cable_link[i]``, then link ``pair_a[j]`` × link ``pair_b[j]`` (segments (·, 2, 3))."""
    nc = cable_seg.shape[0]
    k = nc + pair_a.shape[0]
    P0 = np.empty((k, 3))
    P1 = np.empty((k, 3))
    Q0 = np.empty((k, 3))
    Q1 = np.empty((k, 3))
    for i in range(k):
        if i < nc:
            first = cable_segments[cable_seg[i]]
            second = link_segments[cable_link[i]]
        else:
            first = link_segments[pair_a[i - nc]]
            second = link_segments[pair_b[i - nc]]
        P0[i] = first[0]
        P1[i] = first[1]
        Q0[i] = second[0]
        Q1[i] = second[1]
    return segment_distances(P0, P1, Q0, Q1)


@njit(cache=True)
def _attachment_jacobian(
    index, points, point_jacobians, point_kind, slot_next, slot_F, slot_axis, slot_radius
):
    """(3, n) Jacobian of attachment point ``index``: its own (body point), zero (world point),
    or (∂A/∂B) J_B for a pulley's leaving point A."""
    kind = point_kind[index]
    if kind == BODY_POINT:
        return point_jacobians[index].copy()
    if kind == WORLD_POINT:
        return np.zeros((3, point_jacobians.shape[2]))
    nxt = slot_next[index]
    dA_dB = pulley_exit_jacobian(slot_F[index], slot_axis[index], slot_radius[index], points[nxt])
    return dA_dB @ point_jacobians[nxt]


@njit(cache=True)
def _link_jacobians(index, link_segments, segment_joint, axes, joint_points, revolute, ancestor_or_self):
    """(2, 3, n) Jacobians of the end points of link segment ``index``."""
    on_path = ancestor_or_self[:, segment_joint[index]]
    seg = link_segments[index]
    n = axes.shape[0]
    out = np.empty((2, 3, n))
    out[0] = point_jacobian(seg[0], axes, joint_points, revolute, on_path)
    out[1] = point_jacobian(seg[1], axes, joint_points, revolute, on_path)
    return out


@njit(cache=True)
def pair_gradient(
    index,
    s,
    t,
    cable_segments,
    link_segments,
    cable_seg,
    cable_link,
    pair_a,
    pair_b,
    seg_start,
    seg_end,
    points,
    point_jacobians,
    point_kind,
    slot_next,
    slot_F,
    slot_axis,
    slot_radius,
    segment_joint,
    axes,
    joint_points,
    revolute,
    ancestor_or_self,
):
    """(n,) ∇δ of pair ``index`` with closest-point parameters s, t: n̂ᵀ(J_p − J_q) with
    J_p = (1 − s)J_P0 + s J_P1 (envelope theorem), zero where δ < 1e-12."""
    nc = cable_seg.shape[0]
    if index < nc:
        seg = cable_seg[index]
        P = cable_segments[seg]
        J0 = _attachment_jacobian(
            seg_start[seg], points, point_jacobians, point_kind, slot_next, slot_F, slot_axis, slot_radius
        )
        J1 = _attachment_jacobian(
            seg_end[seg], points, point_jacobians, point_kind, slot_next, slot_F, slot_axis, slot_radius
        )
        link = cable_link[index]
        Q = link_segments[link]
        JQ = _link_jacobians(
            link, link_segments, segment_joint, axes, joint_points, revolute, ancestor_or_self
        )
    else:
        i = index - nc
        P = link_segments[pair_a[i]]
        JP = _link_jacobians(
            pair_a[i], link_segments, segment_joint, axes, joint_points, revolute, ancestor_or_self
        )
        J0 = JP[0]
        J1 = JP[1]
        Q = link_segments[pair_b[i]]
        JQ = _link_jacobians(
            pair_b[i], link_segments, segment_joint, axes, joint_points, revolute, ancestor_or_self
        )
    p = P[0] + s * (P[1] - P[0])
    q = Q[0] + t * (Q[1] - Q[0])
    d = p - q
    dist = math.sqrt(np.dot(d, d))
    if dist < 1e-12:
        return np.zeros(axes.shape[0])
    Jp = (1.0 - s) * J0 + s * J1
    Jq = (1.0 - t) * JQ[0] + t * JQ[1]
    return (d / dist) @ (Jp - Jq)


# ---------------------------------------------------------------- joint limits


@njit(cache=True)
def joint_limit_margin(q, coordinates, q_min, q_max):
    """(h, worst coordinate, gradient sign): h = min_j min(q_max,j − q_j, q_j − q_min,j) over
    ``coordinates`` (q_min, q_max: their limits); sign −1 at an upper limit, +1 at a lower one."""
    iu = 0
    il = 0
    best_u = np.inf
    best_l = np.inf
    for i in range(coordinates.shape[0]):
        qc = q[coordinates[i]]
        upper = q_max[i] - qc
        lower = qc - q_min[i]
        if upper < best_u or i == 0:
            best_u, iu = upper, i
        if lower < best_l or i == 0:
            best_l, il = lower, i
    if best_u <= best_l:
        return best_u, coordinates[iu], -1.0
    return best_l, coordinates[il], 1.0


# ---------------------------------------------------------------- the avoiding acceleration


@njit(cache=True)
def avoiding_acceleration(gradient, v, k1, period, caspr):
    """q̈_a = (k₁ ∇hᵀ − q̇) / T_s, or k₁ (∇hᵀ − q̇) / T_s when ``caspr``."""
    if caspr:
        return k1 * (gradient - v) / period
    return (k1 * gradient - v) / period
