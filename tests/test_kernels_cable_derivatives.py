"""∂L/∂q with the pulley points' motion (∂A/∂B) J_B as a hand loop against the kernel
before the loops (a copy with the numpy product), ≤ 1e-12 relative to the largest entry, at
random states of the three paper robots (SpiderArm routes over swivel pulleys)."""

import numpy as np
import pytest
from numba import njit

from drake_cable.kernels.cable_derivatives import cable_jacobian_derivative_columns
from drake_cable.kernels.cables import BODY_POINT, PULLEY_POINT
from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian


@njit
def derivative_columns_blas(
    points, point_jacobians, point_kind, point_group, pulley_next, pulley_F, pulley_axis, pulley_R,
    group_on_path, axes, revolute, ancestor_or_self, seg_start, seg_end, seg_cable, m, columns, rows,
):  # fmt: skip
    """The reference: the kernel as it was, the pulley motion (∂A/∂B) J_B by @."""
    n = point_jacobians.shape[2]
    N = points.shape[0]
    nc = columns.shape[0]
    # True motion Jacobians of the points (pulley slots move with their next point).
    motion = point_jacobians.copy()
    for i in range(N):
        if point_kind[i] == PULLEY_POINT:
            nxt = pulley_next[i]
            dA = pulley_exit_jacobian(pulley_F[i], pulley_axis[i], pulley_R[i], points[nxt])
            motion[i] = dA @ point_jacobians[nxt]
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


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_the_derivative_loops_equal_the_numpy_product(robots, name):
    robot = robots[name]
    t = robot._kernel_tables
    tree = robot._kernel_tree
    cols = np.arange(robot.n)
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = robot.q_initial + 0.3 * rng.uniform(-1, 1, robot.n)
        terms = robot.tick_terms(q, np.zeros(robot.n))
        args = (terms.cable_points, terms.cable_point_jacobians, t.point_kind, t.point_group,
                t.slot_next, t.slot_F, t.slot_axis, t.slot_radius, t.group_on_path, terms.joint_axes,
                tree.revolute, tree.ancestor_or_self, t.segment_start, t.segment_end,
                t.segment_cable, robot.m, cols, cols)  # fmt: skip
        D = cable_jacobian_derivative_columns(*args)
        D_ref = derivative_columns_blas(*args)
        scale = np.max(np.abs(D_ref))
        assert scale > 0.0
        assert np.max(np.abs(D - D_ref)) <= 1e-12 * scale
    assert (name == "spiderarm") == np.any(np.asarray(t.point_kind) == PULLEY_POINT)  # the pulley branch ran
