"""∂L/∂q: the derivative of the cable Jacobian with respect to the joint positions, analytic.

For a chain of single-DoF joints (every joint here is a stack of revolute and prismatic
joints) with world axes a_k, the translational Jacobian columns of a point P fixed in body b
are J_k = a_k × (P − o_k) (revolute) or a_k (prismatic) for the joints k on b's path to the
world, and for joints j, k on that path

    ∂J_k/∂q_j = a_j × J_k   if j is an ancestor of k or k itself and j is revolute,
    ∂J_k/∂q_j = a_k × J_j   if k is a strict ancestor of j and k is revolute,
    ∂J_k/∂q_j = 0           otherwise (prismatic joints do not turn axes or lever arms).

A cable's row of L is Σ_s u_sᵀ (J_end − J_start) over its segments (world points and a swivel
pulley's leaving point contribute J = 0 there, see :mod:`drake_cable.model.cables`), so

    ∂L_i/∂q_j = Σ_s [ (∂u_s/∂q_j)ᵀ (J_end − J_start) + u_sᵀ (∂J_end/∂q_j − ∂J_start/∂q_j) ],
    ∂u_s/∂q_j = (I − u_s u_sᵀ)(Ṗ_end − Ṗ_start)/ℓ_s,

where Ṗ is the point's true motion (for a pulley's leaving point A: (∂A/∂B) J_B e_j). This is
what the manipulability gradient needs; it replaces n finite-difference evaluations of L.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.kernels.cables import BODY_POINT, PULLEY_POINT
from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian


@njit(cache=True)
def cable_jacobian_derivative(
    points,
    point_jacobians,
    point_kind,
    point_group,
    pulley_next,
    pulley_F,
    pulley_axis,
    pulley_R,
    group_on_path,
    axes,
    revolute,
    ancestor_or_self,
    seg_start,
    seg_end,
    seg_cable,
    m,
):
    """(n, m, n) array D with D[j, i, k] = ∂L[i, k]/∂q_j (model order).

    Args:
        points (N, 3), point_jacobians (N, 3, n): attachment points and their Jacobians (zero
            for world and pulley points). point_kind (N,): WORLD_POINT, BODY_POINT or
            PULLEY_POINT. point_group (N,): the body-group index of body points.
        pulley_next (N,): index of the point after each pulley slot (−1 elsewhere);
            pulley_F, pulley_axis (N, 3), pulley_R (N,): the pulley of each slot.
        group_on_path (G, n): whether coordinate k's joint lies on group g's path to the world.
        axes (n, 3): world joint axes. revolute (n,): True for revolute, False for prismatic.
        ancestor_or_self (n, n): [j, k] true if joint j is joint k or one of its ancestors.
        seg_start, seg_end, seg_cable (S,): segments; m: number of cables.
    """
    columns = np.arange(point_jacobians.shape[2])
    return cable_jacobian_derivative_columns(
        points,
        point_jacobians,
        point_kind,
        point_group,
        pulley_next,
        pulley_F,
        pulley_axis,
        pulley_R,
        group_on_path,
        axes,
        revolute,
        ancestor_or_self,
        seg_start,
        seg_end,
        seg_cable,
        m,
        columns,
        columns,
    )


@njit(cache=True)
def cable_jacobian_derivative_columns(
    points,
    point_jacobians,
    point_kind,
    point_group,
    pulley_next,
    pulley_F,
    pulley_axis,
    pulley_R,
    group_on_path,
    axes,
    revolute,
    ancestor_or_self,
    seg_start,
    seg_end,
    seg_cable,
    m,
    columns,
    rows,
):
    """(n, m, len(columns)) array D with D[j, i, c] = ∂L[i, columns[c]]/∂q_j: the columns of
    :func:`cable_jacobian_derivative` (same arguments, plus ``columns``), each entry computed
    with the same arithmetic, for the joints j in ``rows``; D[j] = 0 for the others. ∂L/∂q_j is
    exactly zero for a joint on no cable's path (no attachment moves with it: every term above
    has a factor of its Jacobian column or of ``path[j]``), so ``rows`` may leave those out
    (e.g. SpiderArm's arm: 6 of its 12 joints), which halves the work there."""
    n = point_jacobians.shape[2]
    N = points.shape[0]
    nc = columns.shape[0]
    # True motion Jacobians of the points (pulley slots move with their next point).
    motion = point_jacobians.copy()
    for i in range(N):
        if point_kind[i] == PULLEY_POINT:
            nxt = pulley_next[i]
            dA = pulley_exit_jacobian(pulley_F[i], pulley_axis[i], pulley_R[i], points[nxt])
            Jb = point_jacobians[nxt]
            for r in range(3):  # motion_i = (∂A/∂B) J_B
                for k in range(n):
                    motion[i, r, k] = dA[r, 0] * Jb[0, k] + dA[r, 1] * Jb[1, k] + dA[r, 2] * Jb[2, k]
    D = np.zeros((n, m, nc))
    ua = np.empty((n, 3))  # u × a_k
    for s in range(seg_start.shape[0]):
        a, b, c = seg_start[s], seg_end[s], seg_cable[s]
        d0, d1, d2 = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1], points[b, 2] - points[a, 2]
        length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if not length > 0.0:  # undefined geometry: NaN for the cable, never a ZeroDivisionError
            D[:, c, :] = np.nan
            continue
        u0, u1, u2 = d0 / length, d1 / length, d2 / length
        for k in range(n):
            ua[k, 0] = u1 * axes[k, 2] - u2 * axes[k, 1]
            ua[k, 1] = u2 * axes[k, 0] - u0 * axes[k, 2]
            ua[k, 2] = u0 * axes[k, 1] - u1 * axes[k, 0]
        # the body ends of the segment (sign +1 at the end point, −1 at the start) and their paths
        b_body = point_kind[b] == BODY_POINT
        a_body = point_kind[a] == BODY_POINT
        path_b = group_on_path[point_group[b]] if b_body else group_on_path[0]
        path_a = group_on_path[point_group[a]] if a_body else group_on_path[0]
        Jb = point_jacobians[b]
        Ja = point_jacobians[a]
        for j in rows:
            # ∂u/∂q_j = (I − uuᵀ) ṗ / ℓ with ṗ the relative motion of the two ends
            p0 = motion[b, 0, j] - motion[a, 0, j]
            p1 = motion[b, 1, j] - motion[a, 1, j]
            p2 = motion[b, 2, j] - motion[a, 2, j]
            along = u0 * p0 + u1 * p1 + u2 * p2
            du0, du1, du2 = (p0 - along * u0) / length, (p1 - along * u1) / length, (p2 - along * u2) / length
            for ci in range(nc):
                k = columns[ci]
                val = du0 * (Jb[0, k] - Ja[0, k])
                val += du1 * (Jb[1, k] - Ja[1, k])
                val += du2 * (Jb[2, k] - Ja[2, k])
                # u · ∂J/∂q_j of each body end
                if b_body and path_b[j] and path_b[k]:
                    if ancestor_or_self[j, k]:
                        if revolute[j]:  # u · (a_j × J_k) = (u × a_j) · J_k
                            val += ua[j, 0] * Jb[0, k] + ua[j, 1] * Jb[1, k] + ua[j, 2] * Jb[2, k]
                    elif ancestor_or_self[k, j] and revolute[k]:  # u · (a_k × J_j)
                        val += ua[k, 0] * Jb[0, j] + ua[k, 1] * Jb[1, j] + ua[k, 2] * Jb[2, j]
                if a_body and path_a[j] and path_a[k]:
                    if ancestor_or_self[j, k]:
                        if revolute[j]:
                            val += -1.0 * (ua[j, 0] * Ja[0, k] + ua[j, 1] * Ja[1, k] + ua[j, 2] * Ja[2, k])
                    elif ancestor_or_self[k, j] and revolute[k]:
                        val += -1.0 * (ua[k, 0] * Ja[0, j] + ua[k, 1] * Ja[1, j] + ua[k, 2] * Ja[2, j])
                D[j, c, ci] += val
    return D
