"""Compiled cable kernels (numba): geometry, the cable Jacobian L, wrenches and generalized
forces of a set of tensions, from the frozen routing tables
(:class:`~drake_cable.model.cable_tables.CableTables`) and the joint kinematics
(:mod:`drake_cable.kernels.kinematics`).

Cables are ideal: massless, inextensible, straight between consecutive attachments. A cable's
length is the sum of its segment lengths plus, when its route starts at a base swivel pulley,
the arc wrapped on the pulley (:mod:`drake_cable.kernels.swivel_pulley`; the constant length
upstream of the pulley is omitted). A segment between two points of one body adds length but
no force; a segment pulls its two end bodies toward each other.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drake_cable.kernels.kinematics import body_poses, joint_kinematics
from drake_cable.kernels.swivel_pulley import pulley_exit_point

#: Kinds of attachment points (``CableTables.point_kind``).
WORLD_POINT, BODY_POINT, PULLEY_POINT = 0, 1, 2

#: The routing arguments of :func:`cable_geometry_into` after X, in order (the names of
#: ``CableTables.geometry_arguments`` without m); the kernel bundles hold them under these names.
ROUTING_ARGUMENTS = [
    "point_group",
    "point_local",
    "point_fixed",
    "pulley_slot",
    "pulley_next",
    "pulley_F",
    "pulley_axis",
    "pulley_R",
    "pulley_cable",
    "seg_start",
    "seg_end",
    "seg_cable",
]


@njit(cache=True)
def cable_geometry_into(
    X,
    point_group,
    point_local,
    point_fixed,
    pulley_slot,
    pulley_next,
    pulley_F,
    pulley_axis,
    pulley_R,
    pulley_cable,
    seg_start,
    seg_end,
    seg_cable,
    P,
    u,
    seg_len,
    lengths,
):
    """Write P (N, 3) world points (slots: the leaving point A), u (S, 3) segment unit vectors,
    (S,) segment lengths and (m,) cable lengths [m] from the group poses X (G, 3, 4) and the
    routing (``CableTables.geometry_arguments`` without m)."""
    N = point_group.shape[0]
    for i in range(N):
        g = point_group[i]
        if g < 0:
            P[i, :] = point_fixed[i]
        else:
            for r in range(3):
                P[i, r] = (
                    X[g, r, 0] * point_local[i, 0]
                    + X[g, r, 1] * point_local[i, 1]
                    + X[g, r, 2] * point_local[i, 2]
                    + X[g, r, 3]
                )
    lengths[:] = 0.0
    for k in range(pulley_slot.shape[0]):
        A0, A1, A2, arc = pulley_exit_point(pulley_F[k], pulley_axis[k], pulley_R[k], P[pulley_next[k]])
        slot = pulley_slot[k]
        P[slot, 0], P[slot, 1], P[slot, 2] = A0, A1, A2
        lengths[pulley_cable[k]] += arc
    for j in range(seg_start.shape[0]):
        a, b = seg_start[j], seg_end[j]
        d0, d1, d2 = P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], P[b, 2] - P[a, 2]
        ln = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        seg_len[j] = ln
        if ln > 0.0:
            u[j, 0], u[j, 1], u[j, 2] = d0 / ln, d1 / ln, d2 / ln
        else:  # a segment of zero length has no direction: NaN, never a ZeroDivisionError
            u[j, 0] = u[j, 1] = u[j, 2] = math.nan
        lengths[seg_cable[j]] += ln


@njit(cache=True)
def cable_geometry(
    X,
    point_group,
    point_local,
    point_fixed,
    pulley_slot,
    pulley_next,
    pulley_F,
    pulley_axis,
    pulley_R,
    pulley_cable,
    seg_start,
    seg_end,
    seg_cable,
    m,
):
    """(P, u, segment lengths, cable lengths), see :func:`cable_geometry_into`; the arguments
    after X are ``CableTables.geometry_arguments``."""
    S = seg_start.shape[0]
    P = np.empty((point_group.shape[0], 3))
    u = np.empty((S, 3))
    seg_len = np.empty(S)
    lengths = np.empty(m)
    cable_geometry_into(
        X,
        point_group,
        point_local,
        point_fixed,
        pulley_slot,
        pulley_next,
        pulley_F,
        pulley_axis,
        pulley_R,
        pulley_cable,
        seg_start,
        seg_end,
        seg_cable,
        P,
        u,
        seg_len,
        lengths,
    )
    return P, u, seg_len, lengths


@njit(cache=True)
def cable_jacobian_rows_into(u, Jp, seg_start, seg_end, seg_cable, L):
    """Write L[c] = Σ over c's segments of uᵀ(J_end − J_start) into L (m, n) (world and pulley
    points: J = 0)."""
    nv = Jp.shape[2]
    L[:] = 0.0
    for j in range(seg_start.shape[0]):
        a, b, c = seg_start[j], seg_end[j], seg_cable[j]
        for k in range(3):
            uk = u[j, k]
            for v in range(nv):
                L[c, v] += uk * (Jp[b, k, v] - Jp[a, k, v])


@njit(cache=True)
def cable_jacobian_rows(u, Jp, seg_start, seg_end, seg_cable, m):
    """(m, n) L, see :func:`cable_jacobian_rows_into`."""
    L = np.empty((m, Jp.shape[2]))
    cable_jacobian_rows_into(u, Jp, seg_start, seg_end, seg_cable, L)
    return L


@njit(cache=True)
def cable_wrenches_into(P, u, point_group, seg_start, seg_end, seg_cable, tensions, X, W):
    """Write the (n_groups, 6) wrenches [torque; force] of the tensions about each group's body
    origin, world frame, into W: each segment pulls its two end points toward each other;
    forces on world points (and pulleys) are dropped; tensions ≤ 0 or NaN apply nothing."""
    W[:] = 0.0
    for j in range(seg_start.shape[0]):
        f = tensions[seg_cable[j]]
        if not f > 0.0:  # cables pull only; NaN and negative tensions apply nothing
            continue
        for end, sign in ((seg_start[j], 1.0), (seg_end[j], -1.0)):
            g = point_group[end]
            if g < 0:
                continue
            f0, f1, f2 = sign * f * u[j, 0], sign * f * u[j, 1], sign * f * u[j, 2]
            r0, r1, r2 = P[end, 0] - X[g, 0, 3], P[end, 1] - X[g, 1, 3], P[end, 2] - X[g, 2, 3]
            W[g, 0] += r1 * f2 - r2 * f1
            W[g, 1] += r2 * f0 - r0 * f2
            W[g, 2] += r0 * f1 - r1 * f0
            W[g, 3] += f0
            W[g, 4] += f1
            W[g, 5] += f2


@njit(cache=True)
def _cable_wrenches(P, u, point_group, seg_start, seg_end, seg_cable, tensions, X):
    """(n_groups, 6) wrenches, see :func:`cable_wrenches_into`."""
    W = np.empty((X.shape[0], 6))
    cable_wrenches_into(P, u, point_group, seg_start, seg_end, seg_cable, tensions, X, W)
    return W


@njit(cache=True)
def _wrenches_and_joint_frames(q, tree, group_joint, tables, tensions):
    """From q (model order): the per-group cable wrenches W (see ``_cable_wrenches``), the group
    poses X and the joints' world axes a and points o. ``tree`` is
    ``KinematicTree.kernel_arguments``, ``tables`` is ``CableTables.geometry_arguments``."""
    order, parent, frame, axis, kind = tree
    R, p, a, o = joint_kinematics(q, order, parent, frame, axis, kind)
    X = body_poses(R, p, group_joint)
    P, u, _, _ = cable_geometry(X, *tables)
    point_group, seg_start, seg_end, seg_cable = tables[0], tables[9], tables[10], tables[11]
    W = _cable_wrenches(P, u, point_group, seg_start, seg_end, seg_cable, tensions, X)
    return W, X, a, o


@njit(cache=True)
def cable_wrenches_at(q, tree, group_joint, tables, tensions):
    """One call from q (model order) to the per-body cable wrenches (see ``_cable_wrenches``):
    compiled forward kinematics, cable geometry and wrench accumulation."""
    return _wrenches_and_joint_frames(q, tree, group_joint, tables, tensions)[0]


@njit(cache=True)
def project_wrenches_into(W, X, group_on_path, a, o, kind, tau):
    """Write the (n,) generalized forces Σ_g J_gᵀ W_g of per-group wrenches W (about the group
    bodies' origins X, world frame), model order, into tau: a revolute joint k (``kind[k] & 1``,
    world axis a_k through o_k) gets a_k · (M_g + (p_g − o_k) × F_g), a prismatic one
    a_k · F_g, from every group on its subtree."""
    n = a.shape[0]
    tau[:] = 0.0
    for g in range(W.shape[0]):
        M0, M1, M2 = W[g, 0], W[g, 1], W[g, 2]
        F0, F1, F2 = W[g, 3], W[g, 4], W[g, 5]
        if M0 == 0.0 and M1 == 0.0 and M2 == 0.0 and F0 == 0.0 and F1 == 0.0 and F2 == 0.0:
            continue
        for k in range(n):
            if not group_on_path[g, k]:
                continue
            if kind[k] & 1:
                r0, r1, r2 = X[g, 0, 3] - o[k, 0], X[g, 1, 3] - o[k, 1], X[g, 2, 3] - o[k, 2]
                t0 = M0 + r1 * F2 - r2 * F1
                t1 = M1 + r2 * F0 - r0 * F2
                t2 = M2 + r0 * F1 - r1 * F0
                tau[k] += a[k, 0] * t0 + a[k, 1] * t1 + a[k, 2] * t2
            else:
                tau[k] += a[k, 0] * F0 + a[k, 1] * F1 + a[k, 2] * F2


@njit(cache=True)
def _project_wrenches(W, X, group_on_path, a, o, kind):
    """(n,) generalized forces, see :func:`project_wrenches_into`."""
    tau = np.empty(a.shape[0])
    project_wrenches_into(W, X, group_on_path, a, o, kind, tau)
    return tau


@njit(cache=True)
def cable_generalized_forces_at(q, tree, group_joint, group_on_path, tables, tensions):
    """One call from q (model order) to the generalized force −Lᵀf of the cables (model
    order, f ≤ 0 and NaN dropped), without a Jacobian: the per-body wrenches of
    ``cable_wrenches_at`` projected on the joint axes (``_project_wrenches``)."""
    W, X, a, o = _wrenches_and_joint_frames(q, tree, group_joint, tables, tensions)
    return _project_wrenches(W, X, group_on_path, a, o, tree[4])
