"""Cable kinematics: lengths l = s1(q), the Jacobian L = ∂l/∂q, segments and the forces a set
of tensions applies, from the frozen routing tables (:mod:`drake_cable.model.cable_tables`).

Cables are ideal: massless, inextensible, straight between consecutive attachments. A cable's
length is the sum of its segment lengths plus, when its route starts at a base swivel pulley,
the arc wrapped on the pulley (:mod:`drake_cable.model.swivel_pulley`; the constant length
upstream of the pulley is omitted). A segment between two points of one body adds length but
no force; a segment pulls its two end bodies toward each other.

The geometry runs in small compiled kernels (numba), because numpy's per-call overhead
dominates on these 4-16 point problems: from body poses (``cable_geometry``), or straight from
q on the compiled kinematic tree (``cable_wrenches_at``, ``cable_generalized_forces_at``, used
by the cable force system at every integrator stage). :class:`CableRouting` evaluates the same
geometry on a Drake plant context (Drake velocity order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from pydrake.multibody.tree import JacobianWrtVariable

from drake_cable.model.cable_tables import BODY_POINT, WORLD_POINT, CableTables
from drake_cable.model.kinematics import body_poses, joint_kinematics
from drake_cable.model.plant import PlantInfo
from drake_cable.model.swivel_pulley import pulley_exit_jacobian, pulley_exit_point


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
    """(P (N, 3) world points (slots: the leaving point A), u (S, 3) segment unit vectors, (S,)
    segment lengths, (m,) cable lengths [m]) from the group poses X (G, 3, 4) and the routing
    (``CableTables.geometry_arguments``). Where the geometry is undefined (a segment of zero
    length: its u; a pulley's next point on its axis or inside it: its point and length) the
    values are NaN (see :func:`drake_cable.model.model_checks.geometry_problem`)."""
    N = point_group.shape[0]
    P = np.empty((N, 3))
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
    lengths = np.zeros(m)
    for k in range(pulley_slot.shape[0]):
        A0, A1, A2, arc = pulley_exit_point(pulley_F[k], pulley_axis[k], pulley_R[k], P[pulley_next[k]])
        slot = pulley_slot[k]
        P[slot, 0], P[slot, 1], P[slot, 2] = A0, A1, A2
        lengths[pulley_cable[k]] += arc
    S = seg_start.shape[0]
    u = np.empty((S, 3))
    seg_len = np.empty(S)
    for j in range(S):
        a, b = seg_start[j], seg_end[j]
        d0, d1, d2 = P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], P[b, 2] - P[a, 2]
        ln = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        seg_len[j] = ln
        if ln > 0.0:
            u[j, 0], u[j, 1], u[j, 2] = d0 / ln, d1 / ln, d2 / ln
        else:  # a segment of zero length has no direction: NaN, never a ZeroDivisionError
            u[j, 0] = u[j, 1] = u[j, 2] = math.nan
        lengths[seg_cable[j]] += ln
    return P, u, seg_len, lengths


@njit(cache=True)
def cable_jacobian_rows(u, Jp, seg_start, seg_end, seg_cable, m):
    """L[c] = Σ over c's segments of uᵀ(J_end − J_start) (world and pulley points: J = 0)."""
    nv = Jp.shape[2]
    L = np.zeros((m, nv))
    for j in range(seg_start.shape[0]):
        a, b, c = seg_start[j], seg_end[j], seg_cable[j]
        for k in range(3):
            uk = u[j, k]
            for v in range(nv):
                L[c, v] += uk * (Jp[b, k, v] - Jp[a, k, v])
    return L


@njit(cache=True)
def _cable_wrenches(P, u, point_group, seg_start, seg_end, seg_cable, tensions, X):
    """(n_groups, 6) wrenches [torque; force] about each group's body origin, world frame."""
    W = np.zeros((X.shape[0], 6))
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
def _project_wrenches(W, X, group_on_path, a, o, kind):
    """(n,) generalized forces Σ_g J_gᵀ W_g of per-group wrenches W (about the group bodies'
    origins X, world frame), model order: a revolute joint k (``kind[k] & 1``, world axis a_k
    through o_k) gets a_k · (M_g + (p_g − o_k) × F_g), a prismatic one a_k · F_g, from every
    group on its subtree."""
    n = a.shape[0]
    tau = np.zeros(n)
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
    return tau


@njit(cache=True)
def cable_generalized_forces_at(q, tree, group_joint, group_on_path, tables, tensions):
    """One call from q (model order) to the generalized force −Lᵀf of the cables (model
    order, f ≤ 0 and NaN dropped), without a Jacobian: the per-body wrenches of
    ``cable_wrenches_at`` projected on the joint axes (``_project_wrenches``)."""
    W, X, a, o = _wrenches_and_joint_frames(q, tree, group_joint, tables, tensions)
    return _project_wrenches(W, X, group_on_path, a, o, tree[4])


@dataclass
class CableState:
    """Cable kinematics at one configuration (Drake velocity order).

    Attributes:
        points: (N, 3) world positions of all attachment points; a pulley's slot holds its
            leaving point A.
        segment_start, segment_end: (S, 3) world end points of every segment (base → distal).
        segment_u: (S, 3) unit vectors start → end.
        lengths: (m,) cable lengths [m], pulley arcs included.
        L: (m, nv) cable Jacobian ∂l/∂v, or None if not requested.
        point_jacobians: (N, 3, nv) translational Jacobians of the points (zero for world and
            pulley points), or None.
    """

    points: np.ndarray
    segment_start: np.ndarray
    segment_end: np.ndarray
    segment_u: np.ndarray
    lengths: np.ndarray
    L: np.ndarray | None
    point_jacobians: np.ndarray | None


class CableRouting:
    """The cable geometry of one robot evaluated on a plant context (Drake velocity order).

    Args:
        tables: the robot's :class:`CableTables`.
        info: the plant and its body map (the bodies of ``tables.group_bodies``).
    """

    def __init__(self, tables: CableTables, info: PlantInfo):
        self.tables = tables
        self.plant = info.plant
        self.m = tables.m
        self.nv = info.plant.num_velocities()
        #: the Drake bodies carrying attachment points, in group order
        self.group_bodies = [info.bodies[name] for name in tables.group_bodies]
        self._group_P_B = [tables.point_local[idx].T.copy() for idx in tables.group_points]
        self._world = self.plant.world_frame()
        self._jacobian_buffer = np.zeros((tables.n_points, 3, self.nv))  # world/pulley rows stay 0

    def point_jacobian(self, index: int, points: np.ndarray, point_jacobians: np.ndarray) -> np.ndarray:
        """(3, n) translational Jacobian of attachment point ``index`` (any column order).

        World points have a zero Jacobian; a pulley's leaving point A moves with the next
        point B: J_A = (∂A/∂B) J_B.
        """
        t = self.tables
        kind = t.point_kind[index]
        if kind == BODY_POINT:
            return point_jacobians[index]
        if kind == WORLD_POINT:
            return np.zeros(point_jacobians.shape[1:])
        nxt = t.slot_next[index]
        dA_dB = pulley_exit_jacobian(t.slot_F[index], t.slot_axis[index], t.slot_radius[index], points[nxt])
        return dA_dB @ point_jacobians[nxt]

    def group_poses(self, context) -> np.ndarray:
        """(n_groups, 3, 4) world poses [R | p] of the bodies carrying attachments."""
        if len(self.group_bodies) == 1:
            return self.group_bodies[0].EvalPoseInWorld(context).GetAsMatrix34()[None]
        if not self.group_bodies:
            return np.zeros((0, 3, 4))
        return np.array([b.EvalPoseInWorld(context).GetAsMatrix34() for b in self.group_bodies])

    def _geometry(self, X: np.ndarray):
        return cable_geometry(X, *self.tables.geometry_arguments)

    def _point_jacobians(self, context, out: np.ndarray) -> np.ndarray:
        """Fill ``out`` (N, 3, nv) with the body points' Jacobians (other rows untouched)."""
        for body, idx, P_B in zip(self.group_bodies, self.tables.group_points, self._group_P_B):
            J = self.plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kV, body.body_frame(), P_B, self._world, self._world
            )
            out[idx] = J.reshape(len(idx), 3, self.nv)
        return out

    def evaluate(self, context, jacobian: bool = True) -> CableState:
        """Cable kinematics at the configuration in the plant ``context``."""
        t = self.tables
        P, u, _, lengths = self._geometry(self.group_poses(context))
        L = Jp = None
        if jacobian:
            Jp = self._point_jacobians(context, np.zeros((t.n_points, 3, self.nv)))
            L = self._rows(u, Jp)
        return CableState(P, P[t.segment_start], P[t.segment_end], u, lengths, L, Jp)

    def jacobian(self, context) -> np.ndarray:
        """(m, nv) cable Jacobian L alone (Drake velocity order), with the least overhead."""
        _, u, _, _ = self._geometry(self.group_poses(context))
        return self._rows(u, self._point_jacobians(context, self._jacobian_buffer))

    def _rows(self, u: np.ndarray, Jp: np.ndarray) -> np.ndarray:
        t = self.tables
        return cable_jacobian_rows(u, Jp, t.segment_start, t.segment_end, t.segment_cable, self.m)

    def body_wrenches(self, context, tensions: np.ndarray) -> np.ndarray:
        """(n_groups, 6) wrenches [torque; force] of the tensions about each body origin
        (bodies in ``group_bodies``), world frame.

        Each segment pulls its two end points toward each other with its cable's tension;
        forces on world points (and pulleys) are dropped. Tensions ≤ 0 (or NaN) apply nothing.
        """
        t = self.tables
        X = self.group_poses(context)
        P, u, _, _ = self._geometry(X)
        return _cable_wrenches(
            P,
            u,
            t.point_group,
            t.segment_start,
            t.segment_end,
            t.segment_cable,
            np.ascontiguousarray(tensions, dtype=float),
            X,
        )
