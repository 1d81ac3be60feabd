"""Compiled avoidance functions (TCST 2023 §V.C): the unilateral dexterity K and its analytic
gradient, the closest cable-link (or link-link) pair with its distance gradient, and the
joint-limit margin (the math behind :mod:`drake_cable.control.manipulability`,
:mod:`drake_cable.control.interference` and :mod:`drake_cable.control.joint_limits`).

Each function's tick is one call on the tick's buffers (:data:`~drake_cable.kernels.tick.TickBuffers`)
and the function's own bundle (tables, settings and scratch, built once); it writes h, its
weight, whether its hard row is imposed, ε, ∇h and the avoiding acceleration
q̈_a = (k₁ ∇hᵀ − q̇) / T_s (or k₁ (∇hᵀ − q̇) / T_s for CASPR's form) into its slot of an
:data:`AvoidanceSlots` bundle (``*_into``), the same for every function; :func:`stack_avoidance`
turns the slots into the QP's hard rows, q̈_A and the diagnostics entries without knowing which
function filled which slot (pink's tasks and limits, compiled).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drake_cable.kernels.cable_derivatives import cable_jacobian_derivative_columns
from drake_cable.kernels.cables import BODY_POINT, WORLD_POINT
from drake_cable.kernels.kinematics import point_jacobian_into
from drake_cable.kernels.segments import segment_distances_into
from drake_cable.kernels.small_linalg import add_into, add_scaled_into, mat_t_vec_into, thin_svd
from drake_cable.kernels.structs import define_struct, use_constructor
from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian


@njit(cache=True)
def avoiding_acceleration(gradient, v, k1, period, caspr):
    """q̈_a = (k₁ ∇hᵀ − q̇) / T_s, or k₁ (∇hᵀ − q̇) / T_s when ``caspr``."""
    if caspr:
        return k1 * (gradient - v) / period
    return (k1 * gradient - v) / period


@njit(cache=True)
def sigmoid_weight(h, buffer, lambda_w):
    """w = 1 / (1 + exp(λ_w (h − ε_buf))) (0 where the exponent exceeds 700)."""
    z = lambda_w * (h - buffer)
    if z > 700.0:
        return 0.0
    return 1.0 / (1.0 + math.exp(z))


@njit(cache=True)
def hard_row_imposed(has_hard, h, hard_limit, hard_band):
    """Whether the hard row is imposed: while h ≤ h_min + Δh, and never without a hard row."""
    return has_hard and h <= hard_limit + hard_band


# ---------------------------------------------------------------- slots

#: One tick's avoidance functions, one slot (row) each, in the order they are evaluated: h,
#: weight w, whether the hard row is imposed, the function's index detail (closest pair, worst
#: coordinate; 0 where it has none), ε, ∇h (k, n) and q̈_a (k, n); and where the diagnostics
#: vector takes h and w (``diag_h``, ``diag_w``: indices, −1 for none).
SLOT_FIELDS = ["h", "weight", "hard", "index", "epsilon", "grad", "qdd", "diag_h", "diag_w"]
AvoidanceSlotsType, AvoidanceSlots = define_struct("AvoidanceSlots", SLOT_FIELDS, __name__)


@njit(cache=True)
def _new_avoidance_slots(*fields):
    """An AvoidanceSlots from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return AvoidanceSlots(*fields)


use_constructor(AvoidanceSlots, _new_avoidance_slots)


@njit(cache=True)
def write_slot(slots, i, h, weight, hard, index, epsilon, grad, qdd):
    """Slot ``i`` of ``slots`` (:data:`AvoidanceSlots`) from one function's evaluation."""
    slots.h[i] = h
    slots.weight[i] = weight
    slots.hard[i] = hard
    slots.index[i] = index
    slots.epsilon[i] = epsilon
    for j in range(grad.shape[0]):
        slots.grad[i, j] = grad[j]
        slots.qdd[i, j] = qdd[j]


@njit(cache=True)
def stack_avoidance(slots, count, v, period, caspr, hard_A, hard_lower, qdd_A, diag):
    """From the first ``count`` slots, in order: their diagnostics entries into ``diag``; the
    hard rows T_s ∇h q̈ ≥ ε − ∇h q̇ of those imposed with ∇h ≠ 0 into ``hard_A``, ``hard_lower``
    (the paper's hard linear constraint with q̇ = q̇_p + T_s q̈); q̈_A = Σ w_i q̈_a,i (÷ n when
    ``caspr``) into ``qdd_A``. Returns the number of hard rows."""
    n = v.shape[0]
    k = 0
    for i in range(count):
        diag[slots.diag_h[i]] = slots.h[i]
        if slots.diag_w[i] >= 0:
            diag[slots.diag_w[i]] = slots.weight[i]
        if not slots.hard[i]:
            continue
        g = slots.grad[i]
        nonzero = False
        for j in range(n):
            if g[j] != 0.0:  # NaN too, as np.any
                nonzero = True
                break
        if nonzero:
            for j in range(n):
                hard_A[k, j] = period * g[j]
            hard_lower[k] = slots.epsilon[i] - np.dot(g, v)  # numpy's dot, the same BLAS call
            k += 1
    for j in range(n):
        qdd_A[j] = 0.0
    for i in range(count):
        w = slots.weight[i]
        if w == 1.0:  # 1.0 · q̈_a is q̈_a itself: no product
            add_into(qdd_A, slots.qdd[i])
        elif w > 0.0:
            add_scaled_into(qdd_A, w, slots.qdd[i])
    if caspr:
        for j in range(n):
            qdd_A[j] /= n
    return k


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
def dexterity_and_gradient(L_c, dL_c, rows):
    """K(L_c) and ∇K from dL_c[j] = ∂L_c/∂q_j (analytic: perturbation of the singular values,
    of the projector P = UUᵀ onto range(L_c), dP = (I − P) dL L⁺ + L⁺ᵀ dLᵀ (I − P), and of
    η = n̂_i* at the minimising entry i*), ∂K/∂q_j for the joints j in ``rows`` (0 for the
    others: where dL_c[j] = 0, on no cable's path, the same arithmetic gives 0)."""
    m, c = L_c.shape
    nq = dL_c.shape[0]
    grad = np.zeros(nq)
    U, sv, Vt = thin_svd(L_c)
    k = sv.shape[0]  # min(m, c)
    s0, sk = sv[0], sv[k - 1]
    if not s0 > 0.0 or sk <= 1e-12 * s0:
        return 0.0, grad
    Ut1 = np.zeros(k)  # Uᵀ 1
    for i in range(m):
        for l in range(k):
            Ut1[l] += U[i, l]
    n = np.ones(m)  # n = (I − UUᵀ) 1
    norm = 0.0
    for i in range(m):
        for l in range(k):
            n[i] -= U[i, l] * Ut1[l]
        norm += n[i] * n[i]
    norm = math.sqrt(norm)
    if norm < 1e-12:
        return 0.0, grad
    nh = n / norm
    i_star = np.argmin(nh)
    eta = nh[i_star]
    g = eta / math.sqrt(eta * eta + 1.0)
    dg = 1.0 / (eta * eta + 1.0) ** 1.5
    ratio = sk / s0
    scale = math.sqrt(m + 1)
    K = ratio * scale * g
    y = np.zeros(c)  # y = L⁺ 1 = V Σ⁻¹ Uᵀ 1
    for l in range(k):
        w = Ut1[l] / sv[l]
        for col in range(c):
            y[col] += Vt[l, col] * w
    Ly = np.empty(m)
    Uta = np.empty(k)
    Vw = np.empty(k)
    dLtn = np.empty(c)
    for j in rows:
        dL = dL_c[j]
        d_max = 0.0  # u₁ᵀ dL v₁ and u_kᵀ dL v_k
        d_min = 0.0
        for i in range(m):
            r1 = 0.0
            rk = 0.0
            ry = 0.0
            for col in range(c):
                r1 += dL[i, col] * Vt[0, col]
                rk += dL[i, col] * Vt[k - 1, col]
                ry += dL[i, col] * y[col]
            d_max += U[i, 0] * r1
            d_min += U[i, k - 1] * rk
            Ly[i] = ry  # dL L⁺ 1
        mat_t_vec_into(U, Ly, Uta)  # Uᵀ (dL L⁺ 1)
        mat_t_vec_into(dL, n, dLtn)  # dLᵀ n
        for l in range(k):  # Σ⁻¹ Vᵀ (dLᵀ n)
            acc = 0.0
            for col in range(c):
                acc += Vt[l, col] * dLtn[col]
            Vw[l] = acc / sv[l]
        # dn = −(a + b): a = (I − UUᵀ) dL L⁺ 1, b = L⁺ᵀ dLᵀ (I − P) 1 = U Σ⁻¹ Vᵀ dLᵀ n
        along = 0.0  # n̂ · dn
        dn_star = 0.0
        for i in range(m):
            a_i = Ly[i]
            b_i = 0.0
            for l in range(k):
                a_i -= U[i, l] * Uta[l]
                b_i += U[i, l] * Vw[l]
            dn = -(a_i + b_i)
            along += nh[i] * dn
            if i == i_star:
                dn_star = dn
        dnh = (dn_star - eta * along) / norm  # the i*-th entry of (dn − n̂ (n̂·dn)) / ‖n‖
        d_ratio = d_min / s0 - sk * d_max / (s0 * s0)
        grad[j] = scale * (d_ratio * g + ratio * dg * dnh)
    return K, grad


@njit(cache=True)
def dexterity_value(L, columns):
    """K of the full cable Jacobian L (m, n) restricted to ``columns``."""
    return unilateral_dexterity(np.ascontiguousarray(L[:, columns]))


#: A manipulability function's bundle: the cable routing and tree arrays ∂L/∂q needs
#: (:func:`~drake_cable.kernels.cable_derivatives.cable_jacobian_derivative_columns`), the
#: cable-driven ``columns``, the ``rows`` of ∇K that can be non-zero (the joints on some cable's
#: path), k₁, T_s, the form flag, the hard row's settings (``has_hard``, K_min, Δh, ε) and
#: scratch L_c (m, n_c).
MANIPULABILITY_FIELDS = [
    "point_kind",
    "point_group",
    "slot_next",
    "slot_F",
    "slot_axis",
    "slot_radius",
    "group_on_path",
    "revolute",
    "ancestor_or_self",
    "seg_start",
    "seg_end",
    "seg_cable",
    "columns",
    "rows",
    "k1",
    "period",
    "caspr",
    "has_hard",
    "hard_limit",
    "hard_band",
    "epsilon",
    "L_c",
]
ManipulabilityDataType, ManipulabilityData = define_struct(
    "ManipulabilityData", MANIPULABILITY_FIELDS, __name__
)


@njit(cache=True)
def _new_manipulability_data(*fields):
    """A ManipulabilityData from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return ManipulabilityData(*fields)


use_constructor(ManipulabilityData, _new_manipulability_data)


@njit(cache=True)
def manipulability(md, tb, v, with_gradient):
    """(K, ∇K (n,), q̈_a (n,)) at the tick in ``tb`` (:data:`TickBuffers`) with the bundle ``md``
    (:data:`ManipulabilityData`); without ``with_gradient``, K alone (from the SVD of L_c) and
    zeros."""
    L = tb.L
    cols = md.columns
    L_c = md.L_c
    for i in range(L.shape[0]):
        for k in range(cols.shape[0]):
            L_c[i, k] = L[i, cols[k]]
    n = L.shape[1]
    if with_gradient:
        dL_c = cable_jacobian_derivative_columns(
            tb.P,
            tb.Jp,
            md.point_kind,
            md.point_group,
            md.slot_next,
            md.slot_F,
            md.slot_axis,
            md.slot_radius,
            md.group_on_path,
            tb.joint_axes,
            md.revolute,
            md.ancestor_or_self,
            md.seg_start,
            md.seg_end,
            md.seg_cable,
            L.shape[0],
            cols,
            md.rows,
        )
        K, grad = dexterity_and_gradient(L_c, dL_c, md.rows)
    else:
        K, grad = unilateral_dexterity(L_c), np.zeros(n)
    return K, grad, avoiding_acceleration(grad, v, md.k1, md.period, md.caspr)


@njit(cache=True)
def manipulability_into(md, tb, v, need_gradient, slots, i):
    """:func:`manipulability` into slot ``i`` (weight 1): ∇K if ``need_gradient`` or a hard
    row is configured; the hard row imposed while K ≤ K_min + Δh."""
    K, grad, qdd = manipulability(md, tb, v, need_gradient or md.has_hard)
    hard = hard_row_imposed(md.has_hard, K, md.hard_limit, md.hard_band)
    write_slot(slots, i, K, 1.0, hard, 0, md.epsilon, grad, qdd)


# ---------------------------------------------------------------- interference


#: An interference function's bundle: the pairs (cable segment × link, then link × link), the
#: cable routing and tree arrays the gradient needs, the settings (buffer, λ_w, hard limit and
#: band; ``has_hard``; ε), k₁, T_s, the form flag and scratch (the pairs' end points, δ, s, t and
#: three Jacobians).
INTERFERENCE_FIELDS = [
    "cable_seg",
    "cable_link",
    "pair_a",
    "pair_b",
    "seg_start",
    "seg_end",
    "point_kind",
    "slot_next",
    "slot_F",
    "slot_axis",
    "slot_radius",
    "segment_joint",
    "revolute",
    "ancestor_or_self",
    "buffer",
    "lambda_w",
    "has_hard",
    "hard_limit",
    "hard_band",
    "epsilon",
    "k1",
    "period",
    "caspr",
    "P0",
    "P1",
    "Q0",
    "Q1",
    "dist",
    "s",
    "t",
    "J0",
    "J1",
    "JQ",
]
InterferenceDataType, InterferenceData = define_struct("InterferenceData", INTERFERENCE_FIELDS, __name__)


@njit(cache=True)
def _new_interference_data(*fields):
    """A InterferenceData from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return InterferenceData(*fields)


use_constructor(InterferenceData, _new_interference_data)


@njit(cache=True)
def pair_distances_into(
    cable_segments, link_segments, cable_seg, cable_link, pair_a, pair_b, P0, P1, Q0, Q1, dist, s, t
):
    """δ, s, t (k,) of the pairs: cable segment ``cable_seg[i]`` × link ``cable_link[i]``, then
    link ``pair_a[j]`` × link ``pair_b[j]`` (segments (·, 2, 3); P0..Q1 (k, 3) scratch)."""
    nc = cable_seg.shape[0]
    for i in range(nc + pair_a.shape[0]):
        if i < nc:
            first = cable_segments[cable_seg[i]]
            second = link_segments[cable_link[i]]
        else:
            first = link_segments[pair_a[i - nc]]
            second = link_segments[pair_b[i - nc]]
        for r in range(3):
            P0[i, r] = first[0, r]
            P1[i, r] = first[1, r]
            Q0[i, r] = second[0, r]
            Q1[i, r] = second[1, r]
    segment_distances_into(P0, P1, Q0, Q1, dist, s, t)


@njit(cache=True)
def pair_distances(cable_segments, link_segments, cable_seg, cable_link, pair_a, pair_b):
    """(δ, s, t), see :func:`pair_distances_into`."""
    k = cable_seg.shape[0] + pair_a.shape[0]
    dist, s, t = np.empty(k), np.empty(k), np.empty(k)
    pair_distances_into(
        cable_segments,
        link_segments,
        cable_seg,
        cable_link,
        pair_a,
        pair_b,
        np.empty((k, 3)),
        np.empty((k, 3)),
        np.empty((k, 3)),
        np.empty((k, 3)),
        dist,
        s,
        t,
    )
    return dist, s, t


@njit(cache=True)
def _attachment_jacobian_into(
    index, points, point_jacobians, point_kind, slot_next, slot_F, slot_axis, slot_radius, J
):
    """J (3, n) of attachment point ``index``: its own (body point), zero (world point), or
    (∂A/∂B) J_B for a pulley's leaving point A."""
    kind = point_kind[index]
    if kind == BODY_POINT:
        J[:] = point_jacobians[index]
    elif kind == WORLD_POINT:
        J[:] = 0.0
    else:
        nxt = slot_next[index]
        dA = pulley_exit_jacobian(slot_F[index], slot_axis[index], slot_radius[index], points[nxt])
        Jb = point_jacobians[nxt]
        for r in range(3):  # J = (∂A/∂B) J_B
            for k in range(J.shape[1]):
                J[r, k] = dA[r, 0] * Jb[0, k] + dA[r, 1] * Jb[1, k] + dA[r, 2] * Jb[2, k]


@njit(cache=True)
def _segment_jacobian_into(seg, joint, axes, joint_points, revolute, ancestor_or_self, t, J):
    """J (3, n) of the point seg[0] + t (seg[1] − seg[0]) of a link segment carried by ``joint``
    ((1 − t) J_0 + t J_1, J_e the end points' Jacobians: the same as the point's own)."""
    n = axes.shape[0]
    on_path = ancestor_or_self[:, joint]
    point = np.empty(3)
    J0 = np.empty((3, n))
    J1 = np.empty((3, n))
    for r in range(3):
        point[r] = seg[0, r]
    point_jacobian_into(point, axes, joint_points, revolute, on_path, J0)
    for r in range(3):
        point[r] = seg[1, r]
    point_jacobian_into(point, axes, joint_points, revolute, on_path, J1)
    for r in range(3):
        for k in range(n):
            J[r, k] = (1.0 - t) * J0[r, k] + t * J1[r, k]


@njit(cache=True)
def pair_gradient(idata, tb, index, s, t):
    """(n,) ∇δ of pair ``index`` with closest-point parameters s, t at the tick in ``tb``:
    n̂ᵀ(J_p − J_q), J_p = (1 − s)J_P0 + s J_P1 (envelope theorem), zero where δ < 1e-12."""
    st = idata
    n = tb.joint_axes.shape[0]
    grad = np.zeros(n)
    nc = st.cable_seg.shape[0]
    Jp, Jq = st.J0, st.JQ
    if index < nc:
        seg = st.cable_seg[index]
        P = tb.cable_segments[seg]
        args = (tb.P, tb.Jp, st.point_kind, st.slot_next, st.slot_F, st.slot_axis, st.slot_radius)
        _attachment_jacobian_into(st.seg_start[seg], *args, st.J0)
        _attachment_jacobian_into(st.seg_end[seg], *args, st.J1)
        for r in range(3):
            for k in range(n):
                Jp[r, k] = (1.0 - s) * st.J0[r, k] + s * st.J1[r, k]
        link = st.cable_link[index]
    else:
        i = index - nc
        P = tb.link_segments[st.pair_a[i]]
        joint = st.segment_joint[st.pair_a[i]]
        _segment_jacobian_into(
            P, joint, tb.joint_axes, tb.joint_points, st.revolute, st.ancestor_or_self, s, Jp
        )
        link = st.pair_b[i]
    Q = tb.link_segments[link]
    joint = st.segment_joint[link]
    _segment_jacobian_into(Q, joint, tb.joint_axes, tb.joint_points, st.revolute, st.ancestor_or_self, t, Jq)
    d0 = P[0, 0] + s * (P[1, 0] - P[0, 0]) - (Q[0, 0] + t * (Q[1, 0] - Q[0, 0]))
    d1 = P[0, 1] + s * (P[1, 1] - P[0, 1]) - (Q[0, 1] + t * (Q[1, 1] - Q[0, 1]))
    d2 = P[0, 2] + s * (P[1, 2] - P[0, 2]) - (Q[0, 2] + t * (Q[1, 2] - Q[0, 2]))
    dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if dist < 1e-12:
        return grad
    n0, n1, n2 = d0 / dist, d1 / dist, d2 / dist
    for k in range(n):  # ∇δ = n̂ᵀ (J_p − J_q)
        grad[k] = n0 * (Jp[0, k] - Jq[0, k]) + n1 * (Jp[1, k] - Jq[1, k]) + n2 * (Jp[2, k] - Jq[2, k])
    return grad


@njit(cache=True)
def interference_distances(idata, tb):
    """δ, s, t of every pair at the tick in ``tb`` into ``idata.dist``, ``.s``, ``.t``."""
    pair_distances_into(
        tb.cable_segments,
        tb.link_segments,
        idata.cable_seg,
        idata.cable_link,
        idata.pair_a,
        idata.pair_b,
        idata.P0,
        idata.P1,
        idata.Q0,
        idata.Q1,
        idata.dist,
        idata.s,
        idata.t,
    )


@njit(cache=True)
def interference(idata, tb, v, with_gradient):
    """(h = δ_min, pair index, weight, hard row imposed, ∇δ (n,), q̈_a (n,)) at the tick in
    ``tb`` (:data:`TickBuffers`) with the bundle ``idata`` (:data:`InterferenceData`); δ, s, t
    of every pair stay in the bundle. ∇δ of the closest pair (:func:`pair_gradient`) only if
    the hard row is imposed or ``with_gradient`` and the weight is positive (else zeros)."""
    st = idata
    interference_distances(st, tb)
    index = np.argmin(st.dist)
    h = st.dist[index]
    hard = hard_row_imposed(st.has_hard, h, st.hard_limit, st.hard_band)
    weight = sigmoid_weight(h, st.buffer, st.lambda_w)
    if hard or (with_gradient and weight > 0.0):
        grad = pair_gradient(st, tb, index, st.s[index], st.t[index])
    else:
        grad = np.zeros(tb.joint_axes.shape[0])
    return h, index, weight, hard, grad, avoiding_acceleration(grad, v, st.k1, st.period, st.caspr)


@njit(cache=True)
def interference_into(idata, tb, v, need_gradient, slots, i):
    """:func:`interference` into slot ``i`` (index: the closest pair)."""
    h, index, weight, hard, grad, qdd = interference(idata, tb, v, need_gradient)
    write_slot(slots, i, h, weight, hard, index, idata.epsilon, grad, qdd)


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


@njit(cache=True)
def joint_limits(q, v, coordinates, q_min, q_max, k1, period, caspr):
    """(h, worst coordinate, ∇h (n,) = ±e_j, q̈_a (n,)) of the joint-limit margin."""
    h, j, sign = joint_limit_margin(q, coordinates, q_min, q_max)
    grad = np.zeros(q.shape[0])
    grad[j] = sign
    return h, j, grad, avoiding_acceleration(grad, v, k1, period, caspr)


#: A joint-limit function's bundle: the coordinates with limits and their limits, k₁, T_s, the
#: form flag, and the weight's and hard row's settings (buffer, λ_w, ``has_hard``, h_min, Δh, ε).
JOINT_LIMITS_FIELDS = [
    "coordinates",
    "q_min",
    "q_max",
    "k1",
    "period",
    "caspr",
    "buffer",
    "lambda_w",
    "has_hard",
    "hard_limit",
    "hard_band",
    "epsilon",
]
JointLimitsDataType, JointLimitsData = define_struct("JointLimitsData", JOINT_LIMITS_FIELDS, __name__)


@njit(cache=True)
def _new_joint_limits_data(*fields):
    """A JointLimitsData from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return JointLimitsData(*fields)


use_constructor(JointLimitsData, _new_joint_limits_data)


@njit(cache=True)
def joint_limits_into(ld, q, v, slots, i):
    """:func:`joint_limits` into slot ``i`` (index: the worst coordinate), with the sigmoid
    weight and the hard row imposed while h ≤ h_min + Δh."""
    h, j, grad, qdd = joint_limits(q, v, ld.coordinates, ld.q_min, ld.q_max, ld.k1, ld.period, ld.caspr)
    hard = hard_row_imposed(ld.has_hard, h, ld.hard_limit, ld.hard_band)
    write_slot(slots, i, h, sigmoid_weight(h, ld.buffer, ld.lambda_w), hard, j, ld.epsilon, grad, qdd)
