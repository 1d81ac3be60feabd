"""Compiled forward kinematics of a cable robot's joint tree (numba), for the hot paths.

Every joint of a model is a stack of single-DoF revolute/prismatic joints
(:class:`~drake_cable.model.kinematic_tree.KinematicTree`): joint k's frame F has the fixed
orientation R_PF (``rotation[k]``) and origin ``location[k]`` in its parent body's frame, and
its unit ``axis[k]`` in F. With R_p, p_p the pose of the parent body and R_F = R_p·R_PF
(R_F = R_p when ``rotated[k]`` is False: the product is skipped, so the arithmetic of
unrotated frames is that of a plain parent-axes joint), joint k's child body has

    R_k = Rot_W(a_k, q_k) · R_F            (revolute)   or R_F              (prismatic)
    p_k = p_p + R_p · location_k + a_k q_k·[prismatic]

with its world axis a_k = R_F axis_k and joint point o_k = p_p + R_p location_k. A point P fixed
in body b has the translational Jacobian columns J_k = a_k × (P − o_k) (revolute) or a_k
(prismatic) for the joints on b's path to the world, and the bias acceleration

    J̇q̇ = Σ_{revolute j on the path} q̇_j a_j × (q̇_j J_j + 2 Σ_{k below j} q̇_k J_k),

the angular bias Σ_{revolute j ≺ revolute k} q̇_j q̇_k a_j × a_k (fixed frame rotations do not
enter these: they only turn the world axes). These replace several Drake calls per tick; tests
check them against the MultibodyPlant to 1e-12.

Each kernel has an ``_into`` form that writes into the caller's arrays (the control tick's
workspace); the plain form allocates them and calls it, so both share their arithmetic.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: The joint-tree arguments of :func:`joint_kinematics` after q, in order (the names of
#: ``KinematicTree.kernel_arguments``); the kernel bundles hold them under these names.
JOINT_ARGUMENTS = ["order", "parent", "frame", "axis", "kind"]


@njit(cache=True)
def joint_kinematics_into(q, order, parent, frame, axis, kind, R, p, a, o):
    """Write per joint (model order) the child-body rotations R (n, 3, 3) and positions p (n, 3),
    world axes a (n, 3) and joint points o (n, 3). The arguments after q are
    ``KinematicTree.kernel_arguments``: ``order`` lists joints parents-first; ``parent`` is the
    joint carrying each joint's parent body (−1: the world); ``frame`` (n, 3, 4) is [R_PF | location];
    ``kind`` is 1 for revolute joints, 0 for prismatic ones, plus 2 where R_PF is not the identity.
    ``order`` may also be a parents-first subset that holds every ancestor of its joints (e.g. the
    joints on some cable's path): only its joints' entries are written.
    Written with scalar loops (no temporaries): it runs at every integrator stage."""
    Rp = np.empty((3, 3))
    Rr = np.empty((3, 3))
    pp = np.empty(3)
    for idx in range(order.shape[0]):
        k = order[idx]
        j = parent[k]
        if j < 0:
            for r in range(3):
                pp[r] = 0.0
                for c in range(3):
                    Rp[r, c] = 1.0 if r == c else 0.0
        else:
            for r in range(3):
                pp[r] = p[j, r]
                for c in range(3):
                    Rp[r, c] = R[j, r, c]
        for r in range(3):
            o[k, r] = (
                pp[r] + Rp[r, 0] * frame[k, 0, 3] + Rp[r, 1] * frame[k, 1, 3] + Rp[r, 2] * frame[k, 2, 3]
            )
        Rf = Rp  # the joint frame's world orientation R_F = R_p · R_PF
        if kind[k] >= 2:
            for r in range(3):
                for c in range(3):
                    Rr[r, c] = (
                        Rp[r, 0] * frame[k, 0, c] + Rp[r, 1] * frame[k, 1, c] + Rp[r, 2] * frame[k, 2, c]
                    )
            Rf = Rr
        for r in range(3):
            a[k, r] = Rf[r, 0] * axis[k, 0] + Rf[r, 1] * axis[k, 1] + Rf[r, 2] * axis[k, 2]
        if kind[k] & 1:
            # R_k = R_F · Rot(axis, q), Rodrigues about the joint's own unit axis: composing
            # about the world axis a = R_F·axis instead (the same rotation) lets a's rounding
            # error grow the next rotation's, so R drifted from orthogonal along long chains
            # (1.7e-9 on a 24-joint snake); this way the error only adds up joint by joint.
            cq, sq = np.cos(q[k]), np.sin(q[k])
            x, y, z = axis[k, 0], axis[k, 1], axis[k, 2]
            C = 1.0 - cq
            m00, m01, m02 = cq + x * x * C, x * y * C - z * sq, x * z * C + y * sq
            m10, m11, m12 = y * x * C + z * sq, cq + y * y * C, y * z * C - x * sq
            m20, m21, m22 = z * x * C - y * sq, z * y * C + x * sq, cq + z * z * C
            for r in range(3):
                f0, f1, f2 = Rf[r, 0], Rf[r, 1], Rf[r, 2]
                R[k, r, 0] = f0 * m00 + f1 * m10 + f2 * m20
                R[k, r, 1] = f0 * m01 + f1 * m11 + f2 * m21
                R[k, r, 2] = f0 * m02 + f1 * m12 + f2 * m22
                p[k, r] = o[k, r]
        else:
            for r in range(3):
                for c in range(3):
                    R[k, r, c] = Rf[r, c]
                p[k, r] = o[k, r] + a[k, r] * q[k]


@njit(cache=True)
def joint_kinematics(q, order, parent, frame, axis, kind):
    """(R, p, a, o), see :func:`joint_kinematics_into`."""
    n = q.shape[0]
    R = np.empty((n, 3, 3))
    p = np.empty((n, 3))
    a = np.empty((n, 3))
    o = np.empty((n, 3))
    joint_kinematics_into(q, order, parent, frame, axis, kind, R, p, a, o)
    return R, p, a, o


@njit(cache=True)
def point_jacobian_into(P, a, o, revolute, on_path, J):
    """Write the (3, n) translational Jacobian of the world point P fixed in a body whose path
    holds ``on_path`` (n,) into J (see the module docstring)."""
    n = a.shape[0]
    for k in range(n):
        if not on_path[k]:
            J[0, k] = 0.0
            J[1, k] = 0.0
            J[2, k] = 0.0
        elif revolute[k]:
            r0, r1, r2 = P[0] - o[k, 0], P[1] - o[k, 1], P[2] - o[k, 2]
            J[0, k] = a[k, 1] * r2 - a[k, 2] * r1
            J[1, k] = a[k, 2] * r0 - a[k, 0] * r2
            J[2, k] = a[k, 0] * r1 - a[k, 1] * r0
        else:
            J[0, k], J[1, k], J[2, k] = a[k, 0], a[k, 1], a[k, 2]


@njit(cache=True)
def point_jacobian(P, a, o, revolute, on_path):
    """(3, n) translational Jacobian, see :func:`point_jacobian_into`."""
    J = np.empty((3, a.shape[0]))
    point_jacobian_into(P, a, o, revolute, on_path, J)
    return J


@njit(cache=True)
def point_bias_into(J, v, a, revolute, on_path, ancestor_or_self, out):
    """Write the (3,) J̇q̇ of the point whose Jacobian is J into ``out`` (module docstring)."""
    n = v.shape[0]
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0
    for j in range(n):
        if not (on_path[j] and revolute[j]) or v[j] == 0.0:
            continue
        w0 = v[j] * J[0, j]
        w1 = v[j] * J[1, j]
        w2 = v[j] * J[2, j]
        for k in range(n):
            if k != j and on_path[k] and ancestor_or_self[j, k]:
                w0 += 2.0 * v[k] * J[0, k]
                w1 += 2.0 * v[k] * J[1, k]
                w2 += 2.0 * v[k] * J[2, k]
        out[0] += v[j] * (a[j, 1] * w2 - a[j, 2] * w1)
        out[1] += v[j] * (a[j, 2] * w0 - a[j, 0] * w2)
        out[2] += v[j] * (a[j, 0] * w1 - a[j, 1] * w0)


@njit(cache=True)
def point_bias(J, v, a, revolute, on_path, ancestor_or_self):
    """(3,) J̇q̇, see :func:`point_bias_into`."""
    out = np.empty(3)
    point_bias_into(J, v, a, revolute, on_path, ancestor_or_self, out)
    return out


@njit(cache=True)
def angular_jacobian_and_bias_into(v, a, revolute, on_path, ancestor_or_self, Jw, bias):
    """Write the (3, n) angular Jacobian (world angular velocity) of a body and its (3,) bias ω̇."""
    n = v.shape[0]
    for k in range(n):
        if on_path[k] and revolute[k]:
            Jw[0, k], Jw[1, k], Jw[2, k] = a[k, 0], a[k, 1], a[k, 2]
        else:
            Jw[0, k], Jw[1, k], Jw[2, k] = 0.0, 0.0, 0.0
    bias[0] = 0.0
    bias[1] = 0.0
    bias[2] = 0.0
    for j in range(n):
        if not (on_path[j] and revolute[j]) or v[j] == 0.0:
            continue
        for k in range(n):
            if k != j and on_path[k] and revolute[k] and ancestor_or_self[j, k]:
                s = v[j] * v[k]
                bias[0] += s * (a[j, 1] * a[k, 2] - a[j, 2] * a[k, 1])
                bias[1] += s * (a[j, 2] * a[k, 0] - a[j, 0] * a[k, 2])
                bias[2] += s * (a[j, 0] * a[k, 1] - a[j, 1] * a[k, 0])


@njit(cache=True)
def angular_jacobian_and_bias(v, a, revolute, on_path, ancestor_or_self):
    """(Jw (3, n), bias (3,)), see :func:`angular_jacobian_and_bias_into`."""
    Jw = np.empty((3, v.shape[0]))
    bias = np.empty(3)
    angular_jacobian_and_bias_into(v, a, revolute, on_path, ancestor_or_self, Jw, bias)
    return Jw, bias


@njit(cache=True)
def body_poses_into(R, p, body_joint, X):
    """Write the (k, 3, 4) world poses [R | p] of the bodies whose last stack joints are
    ``body_joint`` into X."""
    for i in range(body_joint.shape[0]):
        j = body_joint[i]
        for r in range(3):
            for c in range(3):
                X[i, r, c] = R[j, r, c]
            X[i, r, 3] = p[j, r]


@njit(cache=True)
def body_poses(R, p, body_joint):
    """(k, 3, 4) world poses, see :func:`body_poses_into`."""
    X = np.empty((body_joint.shape[0], 3, 4))
    body_poses_into(R, p, body_joint, X)
    return X


@njit(cache=True)
def cable_point_jacobians_into(P, point_group, group_on_path, a, o, revolute, Jp):
    """Write the (N, 3, n) Jacobians of the attachment points into Jp (zero for world and
    pulley points)."""
    for i in range(P.shape[0]):
        g = point_group[i]
        if g >= 0:
            point_jacobian_into(P[i], a, o, revolute, group_on_path[g], Jp[i])
        else:
            Jp[i] = 0.0


@njit(cache=True)
def cable_point_jacobians(P, point_group, group_on_path, a, o, revolute):
    """(N, 3, n) Jacobians of the attachment points, see :func:`cable_point_jacobians_into`."""
    Jp = np.empty((P.shape[0], 3, a.shape[0]))
    cable_point_jacobians_into(P, point_group, group_on_path, a, o, revolute, Jp)
    return Jp


@njit(cache=True)
def segment_points_into(R, p, body_joint, local_segments, out):
    """Write the (k, 2, 3) world end points of body-fixed segments (k bodies) into ``out``."""
    for i in range(body_joint.shape[0]):
        j = body_joint[i]
        for e in range(2):
            x = local_segments[i, e]
            for r in range(3):  # R_j x + p_j
                out[i, e, r] = R[j, r, 0] * x[0] + R[j, r, 1] * x[1] + R[j, r, 2] * x[2] + p[j, r]


@njit(cache=True)
def segment_points(R, p, body_joint, local_segments):
    """(k, 2, 3) world end points of body-fixed segments, see :func:`segment_points_into`."""
    out = np.empty((body_joint.shape[0], 2, 3))
    segment_points_into(R, p, body_joint, local_segments, out)
    return out
