"""Every model term of one control tick in one compiled call (what
:meth:`~drake_cable.model.robot.CableRobot.update_tick_terms` computes).

From (q, q̇): the joint kinematics, the cable points, lengths, point Jacobians and L, the
actuation matrix B = [−Lᵀ, A], the operational coordinates x, J and J̇q̇ (points' selected
world axes, then the selected angles of the oriented frame; see
:mod:`drake_cable.model.operational_space`), the cable and link segments, and the state in
Drake's order for the plant context, and, where the compiled dynamics cover the robot
(``with_dynamics``, :mod:`drake_cable.model.dynamics_coverage`), M, C(q, q̇)q̇ and G
(:func:`drake_cable.kernels.dynamics.dynamics_terms_into`). The robot's tables come in one bundle
(:data:`TickStatic`), the outputs and scratch arrays in another (:data:`TickBuffers`); nothing
is allocated.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.kernels.cables import ROUTING_ARGUMENTS, cable_geometry_into, cable_jacobian_rows_into
from drake_cable.kernels.dynamics import dynamics_terms_into
from drake_cable.kernels.kinematics import (
    JOINT_ARGUMENTS,
    angular_jacobian_and_bias_into,
    body_poses_into,
    cable_point_jacobians_into,
    joint_kinematics_into,
    point_bias_into,
    point_jacobian_into,
    segment_points_into,
)
from drake_cable.kernels.rotations import rotation_to_rpy
from drake_cable.kernels.structs import define_struct, use_constructor

#: A robot's tables for the tick: the joint tree (``KinematicTree.kernel_arguments``, revolute,
#: ancestor_or_self), the cable routing (``CableTables``), the direct actuation matrix A (n, p),
#: the operational space (``OperationalSpace.kernel_arguments``), the body segments, the
#: model → Drake coordinate indices, and the mass properties of the compiled dynamics
#: (``DynamicsTables.kernel_arguments`` after the tree's order, parent, revolute; used only
#: where ``with_dynamics``).
TICK_STATIC_FIELDS = [
    *JOINT_ARGUMENTS,
    "revolute",
    "ancestor_or_self",
    "group_joint",
    "group_on_path",
    *ROUTING_ARGUMENTS,
    "A",
    "op_joint",
    "op_offset",
    "op_on_path",
    "row_point",
    "row_axis",
    "orientation_joint",
    "orientation_on_path",
    "orientation_rotation",
    "rotated",
    "angle_axes",
    "segment_joint",
    "segment_local",
    "q_index",
    "v_index",
    "with_dynamics",
    "mass",
    "com",
    "inertia",
    "gravity",
]
TickStaticType, TickStatic = define_struct("TickStatic", TICK_STATIC_FIELDS, __name__)


@njit(cache=True)
def _new_tick_static(*fields):
    """A TickStatic from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return TickStatic(*fields)


use_constructor(TickStatic, _new_tick_static)

#: The tick's outputs (the arrays of a :class:`~drake_cable.model.tick_terms.TickTerms`) and
#: scratch: joint rotations R and positions p, group poses X, segment unit vectors u and
#: lengths, a point's Jacobian and bias, the angular Jacobian and bias, the angles; M, C, G
#: and the dynamics' scratch (written only where ``TickStatic.with_dynamics``).
TICK_BUFFER_FIELDS = [
    "x_drake",
    "R",
    "p",
    "joint_axes",
    "joint_points",
    "X",
    "P",
    "u",
    "seg_len",
    "lengths",
    "Jp",
    "L",
    "B",
    "x",
    "J",
    "Jdot_v",
    "R_op",
    "cable_segments",
    "link_segments",
    "Jt",
    "bias_t",
    "Jw",
    "bias_w",
    "point",
    "angles",
    "M",
    "C",
    "G",
    "dynamics_work",
]
TickBuffersType, TickBuffers = define_struct("TickBuffers", TICK_BUFFER_FIELDS, __name__)


@njit(cache=True)
def _new_tick_buffers(*fields):
    """A TickBuffers from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return TickBuffers(*fields)


use_constructor(TickBuffers, _new_tick_buffers)


@njit(cache=True)
def tick_kinematics(st, out, q, v):
    """Fill ``out`` (:data:`TickBuffers`) from (q, q̇) with the tables ``st``
    (:data:`TickStatic`); link segments only if ``out.link_segments`` has rows, the
    orientation rows (and ``out.R_op``) only if ``st.angle_axes`` is not empty, M, C, G only if
    ``st.with_dynamics``. Returns whether
    the cable lengths and L are finite (the cable geometry is defined at q)."""
    n = q.shape[0]
    m = out.L.shape[0]
    R, p, a, o = out.R, out.p, out.joint_axes, out.joint_points
    joint_kinematics_into(q, st.order, st.parent, st.frame, st.axis, st.kind, R, p, a, o)
    body_poses_into(R, p, st.group_joint, out.X)
    P = out.P
    cable_geometry_into(
        out.X,
        st.point_group,
        st.point_local,
        st.point_fixed,
        st.pulley_slot,
        st.pulley_next,
        st.pulley_F,
        st.pulley_axis,
        st.pulley_R,
        st.pulley_cable,
        st.seg_start,
        st.seg_end,
        st.seg_cable,
        P,
        out.u,
        out.seg_len,
        out.lengths,
    )
    cable_point_jacobians_into(P, st.point_group, st.group_on_path, a, o, st.revolute, out.Jp)
    L = out.L
    cable_jacobian_rows_into(out.u, out.Jp, st.seg_start, st.seg_end, st.seg_cable, L)
    B, A = out.B, st.A
    for i in range(n):
        for c in range(m):
            B[i, c] = -L[c, i]
        for c in range(A.shape[1]):
            B[i, m + c] = A[i, c]
    # operational space: the point rows, then the angles
    x, J, Jdot_v = out.x, out.J, out.Jdot_v
    Jt, bias_t, point = out.Jt, out.bias_t, out.point
    row_point, row_axis = st.row_point, st.row_axis
    row = 0
    for k in range(st.op_joint.shape[0]):
        j = st.op_joint[k]
        off = st.op_offset[k]
        for r in range(3):  # point = R_j off + p_j
            point[r] = R[j, r, 0] * off[0] + R[j, r, 1] * off[1] + R[j, r, 2] * off[2] + p[j, r]
        point_jacobian_into(point, a, o, st.revolute, st.op_on_path[k], Jt)
        point_bias_into(Jt, v, a, st.revolute, st.op_on_path[k], st.ancestor_or_self, bias_t)
        while row < row_point.shape[0] and row_point[row] == k:
            ax = row_axis[row]
            x[row] = point[ax]
            for c in range(n):
                J[row, c] = Jt[ax, c]
            Jdot_v[row] = bias_t[ax]
            row += 1
    axes = st.angle_axes
    if axes.shape[0] > 0:
        R_op = out.R_op
        jo = st.orientation_joint
        if st.rotated:
            Ro = st.orientation_rotation
            for r in range(3):  # R_op = R_jo R_o
                for c in range(3):
                    R_op[r, c] = R[jo, r, 0] * Ro[0, c] + R[jo, r, 1] * Ro[1, c] + R[jo, r, 2] * Ro[2, c]
        else:
            R_op[:] = R[jo]
        Jw, bias_w, angles = out.Jw, out.bias_w, out.angles
        angular_jacobian_and_bias_into(
            v, a, st.revolute, st.orientation_on_path, st.ancestor_or_self, Jw, bias_w
        )
        rotation_to_rpy(R_op, angles)
        for i in range(axes.shape[0]):
            ax = axes[i]
            x[row + i] = angles[ax]
            for c in range(n):
                J[row + i, c] = Jw[ax, c]
            Jdot_v[row + i] = bias_w[ax]
    cs = out.cable_segments
    for s in range(st.seg_start.shape[0]):
        cs[s, 0] = P[st.seg_start[s]]
        cs[s, 1] = P[st.seg_end[s]]
    if out.link_segments.shape[0] > 0:
        segment_points_into(R, p, st.segment_joint, st.segment_local, out.link_segments)
    if st.with_dynamics:
        dynamics_terms_into(
            st.order,
            st.parent,
            st.revolute,
            st.mass,
            st.com,
            st.inertia,
            st.gravity,
            R,
            p,
            a,
            o,
            v,
            out.dynamics_work,
            out.M,
            out.C,
            out.G,
        )
    nq = st.q_index.shape[0]
    xd = out.x_drake
    for i in range(nq):
        xd[st.q_index[i]] = q[i]
    for i in range(st.v_index.shape[0]):
        xd[nq + st.v_index[i]] = v[i]
    for c in range(m):  # the cable geometry is defined: finite lengths and L
        if not np.isfinite(out.lengths[c]):
            return False
        for k in range(n):
            if not np.isfinite(L[c, k]):
                return False
    return True
