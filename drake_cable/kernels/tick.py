"""Every kinematic term of one control tick in one compiled call (what
:meth:`~drake_cable.model.robot.CableRobot.tick_terms` needs besides Drake's M, C, G).

From (q, q̇): the joint kinematics, the cable points, lengths, point Jacobians and L, the
actuation matrix B = [−Lᵀ, A], the operational coordinates x, J and J̇q̇ (points' selected
world axes, then the selected angles of the oriented frame; see
:mod:`drake_cable.model.operational_space`), the cable and link segments, and the state in
Drake's order for the plant context. Everything is written into the caller's arrays; the
arithmetic is that of the separate kernels it calls, in the same order.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.kernels.cables import cable_geometry, cable_jacobian_rows
from drake_cable.kernels.kinematics import (
    angular_jacobian_and_bias,
    body_poses,
    cable_point_jacobians,
    joint_kinematics,
    point_bias,
    point_jacobian,
    segment_points,
)
from drake_cable.kernels.rotations import rotation_to_rpy


@njit(cache=True)
def tick_kinematics(
    q,
    v,
    # the joint tree (KinematicTree.kernel_arguments, revolute, ancestor_or_self)
    order,
    parent,
    frame,
    axis,
    kind,
    revolute,
    ancestor_or_self,
    # the cable routing (CableTables)
    group_joint,
    group_on_path,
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
    A,
    # the operational space: per point its joint, offset and path; per point row its point and axis
    op_joint,
    op_offset,
    op_on_path,
    row_point,
    row_axis,
    orientation_joint,
    orientation_on_path,
    orientation_rotation,
    rotated,
    angle_axes,
    # link segments
    segment_joint,
    segment_local,
    with_segments,
    # Drake's order
    q_index,
    v_index,
    # outputs
    x_drake,
    P,
    lengths,
    Jp,
    L,
    B,
    x,
    J,
    Jdot_v,
    R_op,
    cable_segments,
    link_segments,
    joint_axes,
    joint_points,
):
    """Fill the output arrays (see the module docstring); ``angle_axes`` empty: no orientation
    rows (``R_op`` is then left as it is)."""
    n = q.shape[0]
    m = L.shape[0]
    R, p, a, o = joint_kinematics(q, order, parent, frame, axis, kind)
    joint_axes[:] = a
    joint_points[:] = o
    X = body_poses(R, p, group_joint)
    P_, u, _, lengths_ = cable_geometry(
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
    )
    P[:] = P_
    lengths[:] = lengths_
    Jp_ = cable_point_jacobians(P_, point_group, group_on_path, a, o, revolute)
    Jp[:] = Jp_
    L_ = cable_jacobian_rows(u, Jp_, seg_start, seg_end, seg_cable, m)
    L[:] = L_
    for i in range(n):
        for c in range(m):
            B[i, c] = -L_[c, i]
        for c in range(A.shape[1]):
            B[i, m + c] = A[i, c]
    # operational space: the point rows, then the angles
    row = 0
    for k in range(op_joint.shape[0]):
        j = op_joint[k]
        point = R[j] @ op_offset[k] + p[j]
        Jt = point_jacobian(point, a, o, revolute, op_on_path[k])
        bias_t = point_bias(Jt, v, a, revolute, op_on_path[k], ancestor_or_self)
        while row < row_point.shape[0] and row_point[row] == k:
            ax = row_axis[row]
            x[row] = point[ax]
            J[row] = Jt[ax]
            Jdot_v[row] = bias_t[ax]
            row += 1
    if angle_axes.shape[0] > 0:
        Rb = R[orientation_joint]
        if rotated:
            R_op[:] = Rb @ orientation_rotation
        else:
            R_op[:] = Rb
        Jw, bias_w = angular_jacobian_and_bias(v, a, revolute, orientation_on_path, ancestor_or_self)
        angles = np.empty(3)
        rotation_to_rpy(R_op, angles)
        for i in range(angle_axes.shape[0]):
            ax = angle_axes[i]
            x[row + i] = angles[ax]
            J[row + i] = Jw[ax]
            Jdot_v[row + i] = bias_w[ax]
    S = seg_start.shape[0]
    for s in range(S):
        cable_segments[s, 0] = P_[seg_start[s]]
        cable_segments[s, 1] = P_[seg_end[s]]
    if with_segments and segment_joint.shape[0] > 0:
        link_segments[:] = segment_points(R, p, segment_joint, segment_local)
    nq = q_index.shape[0]
    for i in range(nq):
        x_drake[q_index[i]] = q[i]
    for i in range(v_index.shape[0]):
        x_drake[nq + v_index[i]] = v[i]
