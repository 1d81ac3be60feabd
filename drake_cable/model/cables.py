"""Cable kinematics: routing, swivel pulleys, lengths l = s1(q), the Jacobian L = ∂l/∂q,
segments and the forces a set of tensions applies.

Cables are ideal: massless, inextensible, straight between consecutive attachments. A cable's
length is the sum of its segment lengths plus, when its route starts at a base swivel pulley,
the arc wrapped on the pulley (the constant length upstream of the pulley is omitted).

The swivel pulley (CASPR's ``base_rotating_pulley``): fixed point F (world), entry/swivel axis
v (unit), radius R, and the next attachment B. The pulley plane contains v and B; its centre is
C = F + R·e with e the unit component of B − F perpendicular to v; the cable leaves the pulley
tangentially at A = C + ρ²(B − C) − ρ√(1 − ρ²)·(n̂ × (B − C)), ρ = R/|B − C|, n̂ = unit(v × (B − F));
the wrapped arc is R·θ_A with θ_A the angle from F − C to A − C. The segment used for the
Jacobian and for interference is A → B, and ∂l/∂q = u_ABᵀ J_B exactly (the arc and the motion
of A cancel to first order).

Everything here works in Drake's velocity order; :class:`~drake_cable.model.robot.CableRobot`
maps to the model's order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from pydrake.multibody.tree import JacobianWrtVariable

from drake_cable.model.kinematics import body_poses, joint_kinematics
from drake_cable.model.plant import PlantInfo
from drake_cable.model.schema import WORLD, RobotSpec


def pulley_exit_points(
    F: np.ndarray, axis: np.ndarray, radius: np.ndarray, B: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Tangent (leaving) points and wrapped arc lengths of swivel pulleys.

    Works in the pulley plane with basis (−e, v) centred on C: B sits at (R − |d⊥|, d·v) and
    the leaving point at angle θ_A = atan2(d·v, R − |d⊥|) − acos(R/|B − C|) (mod 2π) from F,
    which is the same point as the closed form in the module docstring.

    Args:
        F: (k, 3) fixed entry points, world [m].
        axis: (k, 3) unit entry/swivel axes.
        radius: (k,) pulley radii [m].
        B: (k, 3) next attachment points, world [m].

    Returns:
        (A, arc): (k, 3) leaving points, world [m]; (k,) wrapped arc lengths [m]. Where B lies
        on the swivel axis or inside the pulley the geometry is undefined and NaN is returned.
    """
    d = B - F
    s = np.einsum("ij,ij->i", d, axis)
    d_perp = d - s[:, None] * axis
    r_perp = np.sqrt(np.einsum("ij,ij->i", d_perp, d_perp))
    with np.errstate(invalid="ignore", divide="ignore"):
        e = d_perp / r_perp[:, None]
        xb = radius - r_perp
        theta = np.mod(np.arctan2(s, xb) - np.arccos(radius / np.hypot(xb, s)), 2.0 * np.pi)
    A = F + (radius * (1.0 - np.cos(theta)))[:, None] * e + (radius * np.sin(theta))[:, None] * axis
    return A, radius * theta


@njit(cache=True)
def _pulley_exit_point(F, a, R, B):
    """Scalar kernel of :func:`pulley_exit_points` for one pulley: (A_x, A_y, A_z, arc)."""
    d0, d1, d2 = B[0] - F[0], B[1] - F[1], B[2] - F[2]
    s = d0 * a[0] + d1 * a[1] + d2 * a[2]
    p0, p1, p2 = d0 - s * a[0], d1 - s * a[1], d2 - s * a[2]
    r_perp = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    xb = R - r_perp
    dist = math.sqrt(xb * xb + s * s)
    if r_perp == 0.0 or dist <= R:
        return np.nan, np.nan, np.nan, np.nan
    theta = math.atan2(s, xb) - math.acos(R / dist)
    if theta < 0.0:
        theta += 2.0 * math.pi
    c1 = R * (1.0 - math.cos(theta)) / r_perp
    c2 = R * math.sin(theta)
    return F[0] + c1 * p0 + c2 * a[0], F[1] + c1 * p1 + c2 * a[1], F[2] + c1 * p2 + c2 * a[2], R * theta


@njit(cache=True)
def pulley_exit_jacobian(F, a, R, B):
    """(3, 3) ∂A/∂B of a swivel pulley's leaving point, by central differences (h = 1e-6 m)."""
    J = np.empty((3, 3))
    h = 1e-6
    for k in range(3):
        Bp = B.copy()
        Bm = B.copy()
        Bp[k] += h
        Bm[k] -= h
        p0, p1, p2, _ = _pulley_exit_point(F, a, R, Bp)
        m0, m1, m2, _ = _pulley_exit_point(F, a, R, Bm)
        J[0, k] = (p0 - m0) / (2.0 * h)
        J[1, k] = (p1 - m1) / (2.0 * h)
        J[2, k] = (p2 - m2) / (2.0 * h)
    return J


@njit(cache=True)
def _cable_geometry(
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
    """Points, segment unit vectors and lengths, cable lengths (see CableRouting.evaluate)."""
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
        A0, A1, A2, arc = _pulley_exit_point(pulley_F[k], pulley_axis[k], pulley_R[k], P[pulley_next[k]])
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
        u[j, 0], u[j, 1], u[j, 2] = d0 / ln, d1 / ln, d2 / ln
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
def _wrenches_and_joint_frames(q, kinematics, group_joint, tables, tensions):
    """From q (model order): the per-group cable wrenches W (see ``_cable_wrenches``), the group
    poses X and the joints' world axes a and points o. ``kinematics`` is ``CableRobot._kin``,
    ``tables`` is ``CableRouting._tables``."""
    order, parent, location, axis, revolute = kinematics
    R, p, a, o = joint_kinematics(q, order, parent, location, axis, revolute)
    X = body_poses(R, p, group_joint)
    P, u, _, _ = _cable_geometry(X, *tables)
    point_group, seg_start, seg_end, seg_cable = tables[0], tables[9], tables[10], tables[11]
    W = _cable_wrenches(P, u, point_group, seg_start, seg_end, seg_cable, tensions, X)
    return W, X, a, o


@njit(cache=True)
def cable_wrenches_at(q, kinematics, group_joint, tables, tensions):
    """One call from q (model order) to the per-body cable wrenches (see ``_cable_wrenches``):
    compiled forward kinematics, cable geometry and wrench accumulation."""
    return _wrenches_and_joint_frames(q, kinematics, group_joint, tables, tensions)[0]


@njit(cache=True)
def _project_wrenches(W, X, group_on_path, a, o, revolute):
    """(n,) generalized forces Σ_g J_gᵀ W_g of per-group wrenches W (about the group bodies'
    origins X, world frame), model order: a revolute joint k (world axis a_k through o_k) gets
    a_k · (M_g + (p_g − o_k) × F_g), a prismatic one a_k · F_g, from every group on its subtree."""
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
            if revolute[k]:
                r0, r1, r2 = X[g, 0, 3] - o[k, 0], X[g, 1, 3] - o[k, 1], X[g, 2, 3] - o[k, 2]
                t0 = M0 + r1 * F2 - r2 * F1
                t1 = M1 + r2 * F0 - r0 * F2
                t2 = M2 + r0 * F1 - r1 * F0
                tau[k] += a[k, 0] * t0 + a[k, 1] * t1 + a[k, 2] * t2
            else:
                tau[k] += a[k, 0] * F0 + a[k, 1] * F1 + a[k, 2] * F2
    return tau


@njit(cache=True)
def cable_generalized_forces_at(q, kinematics, group_joint, group_on_path, tables, tensions):
    """One call from q (model order) to the generalized force −Lᵀf of the cables (model
    order, f ≤ 0 and NaN dropped), without a Jacobian: the per-body wrenches of
    ``cable_wrenches_at`` projected on the joint axes (``_project_wrenches``)."""
    W, X, a, o = _wrenches_and_joint_frames(q, kinematics, group_joint, tables, tensions)
    return _project_wrenches(W, X, group_on_path, a, o, kinematics[4])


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
    """The compiled cable routes of one robot on one plant.

    Attachment points are numbered 0..N-1 in route order. Points on the same body form a
    group; each group needs one body pose (and one Jacobian call) per evaluation. The
    geometry itself runs in small compiled kernels (numba), because numpy's per-call overhead
    dominates on these 4-16 point problems.
    """

    def __init__(self, spec: RobotSpec, info: PlantInfo):
        self.plant = info.plant
        self.m = spec.m
        self.nv = info.plant.num_velocities()
        fixed, owner, local = [], [], []
        starts, ends, seg_cable = [], [], []
        pulley_slot, pulley_next, pulley_F, pulley_axis, pulley_R, pulley_cable = [], [], [], [], [], []
        for c, cable in enumerate(spec.cables):
            first = len(fixed)
            for a in cable.route:
                body_point = a.kind == "body"
                fixed.append(np.zeros(3) if body_point else a.point.copy())
                owner.append(a.body if body_point else WORLD)
                local.append(a.point if body_point else np.zeros(3))
                if a.kind == "pulley":
                    pulley_slot.append(len(fixed) - 1)
                    pulley_next.append(len(fixed))
                    pulley_F.append(a.point)
                    pulley_axis.append(a.axis)
                    pulley_R.append(a.radius)
                    pulley_cable.append(c)
            for i in range(first, len(fixed) - 1):
                starts.append(i)
                ends.append(i + 1)
                seg_cable.append(c)
        self.n_points = len(fixed)
        self.point_body = owner
        #: per point: "world", "body" or "pulley" (a pulley's slot holds its leaving point A)
        self.point_kind = ["body" if o != WORLD else "world" for o in owner]
        for slot in pulley_slot:
            self.point_kind[slot] = "pulley"
        group_names = list(dict.fromkeys(o for o in owner if o != WORLD))
        self.group_bodies = [info.bodies[name] for name in group_names]
        self.group_points = [np.array([i for i, o in enumerate(owner) if o == name]) for name in group_names]
        self._group_P_B = [np.array([local[i] for i in idx]).T.copy() for idx in self.group_points]
        self._point_group = np.array([group_names.index(o) if o != WORLD else -1 for o in owner])
        self._point_local = np.array(local, dtype=float)
        self._point_fixed = np.array(fixed, dtype=float)
        self.segment_start_index = np.array(starts)
        self.segment_end_index = np.array(ends)
        self.segment_cable = np.array(seg_cable)
        self._pulley_slot = np.array(pulley_slot, dtype=np.int64)
        self._pulley_next = np.array(pulley_next, dtype=np.int64)
        self._pulley_F = np.array(pulley_F, dtype=float).reshape(-1, 3)
        self._pulley_axis = np.array(pulley_axis, dtype=float).reshape(-1, 3)
        self._pulley_R = np.array(pulley_R, dtype=float)
        self._pulley_cable = np.array(pulley_cable, dtype=np.int64)
        # The routing tables in the order the compiled kernels unpack them (``_geometry``,
        # ``_wrenches_and_joint_frames``).
        self._tables = (
            self._point_group,
            self._point_local,
            self._point_fixed,
            self._pulley_slot,
            self._pulley_next,
            self._pulley_F,
            self._pulley_axis,
            self._pulley_R,
            self._pulley_cable,
            self.segment_start_index,
            self.segment_end_index,
            self.segment_cable,
            self.m,
        )
        self._world = self.plant.world_frame()
        self._jacobian_buffer = np.zeros((self.n_points, 3, self.nv))  # world/pulley rows stay 0

    @property
    def has_pulleys(self) -> bool:
        return len(self._pulley_slot) > 0

    def pulley_parameters(self):
        """(cable indices, F, axis, radius) of the pulley-started cables."""
        return self._pulley_cable, self._pulley_F, self._pulley_axis, self._pulley_R

    def point_jacobian(self, index: int, points: np.ndarray, point_jacobians: np.ndarray) -> np.ndarray:
        """(3, n) translational Jacobian of attachment point ``index`` (any column order).

        World points have a zero Jacobian; a pulley's leaving point A moves with the next
        point B: J_A = (∂A/∂B) J_B.
        """
        kind = self.point_kind[index]
        if kind == "body":
            return point_jacobians[index]
        if kind == "world":
            return np.zeros(point_jacobians.shape[1:])
        k = int(np.flatnonzero(self._pulley_slot == index)[0])
        dA_dB = pulley_exit_jacobian(
            self._pulley_F[k], self._pulley_axis[k], self._pulley_R[k], points[self._pulley_next[k]]
        )
        return dA_dB @ point_jacobians[self._pulley_next[k]]

    def group_poses(self, context) -> np.ndarray:
        """(n_groups, 3, 4) world poses [R | p] of the bodies carrying attachments."""
        if len(self.group_bodies) == 1:
            return self.group_bodies[0].EvalPoseInWorld(context).GetAsMatrix34()[None]
        return np.array([b.EvalPoseInWorld(context).GetAsMatrix34() for b in self.group_bodies])

    def _geometry(self, X: np.ndarray):
        return _cable_geometry(X, *self._tables)

    def _point_jacobians(self, context, out: np.ndarray) -> np.ndarray:
        """Fill ``out`` (N, 3, nv) with the body points' Jacobians (other rows untouched)."""
        for body, idx, P_B in zip(self.group_bodies, self.group_points, self._group_P_B):
            J = self.plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kV, body.body_frame(), P_B, self._world, self._world
            )
            out[idx] = J.reshape(len(idx), 3, self.nv)
        return out

    def evaluate(self, context, jacobian: bool = True) -> CableState:
        """Cable kinematics at the configuration in the plant ``context``."""
        P, u, _, lengths = self._geometry(self.group_poses(context))
        L = Jp = None
        if jacobian:
            Jp = self._point_jacobians(context, np.zeros((self.n_points, 3, self.nv)))
            L = self._rows(u, Jp)
        return CableState(P, P[self.segment_start_index], P[self.segment_end_index], u, lengths, L, Jp)

    def jacobian(self, context) -> np.ndarray:
        """(m, nv) cable Jacobian L alone (Drake velocity order), with the least overhead."""
        _, u, _, _ = self._geometry(self.group_poses(context))
        return self._rows(u, self._point_jacobians(context, self._jacobian_buffer))

    def _rows(self, u: np.ndarray, Jp: np.ndarray) -> np.ndarray:
        return cable_jacobian_rows(
            u, Jp, self.segment_start_index, self.segment_end_index, self.segment_cable, self.m
        )

    def wrenches_at(self, q: np.ndarray, kinematics: tuple, group_joint: np.ndarray, tensions) -> np.ndarray:
        """As :meth:`body_wrenches`, from q (model order) and the robot's kinematic tables
        (``CableRobot._kin``, ``_group_joint``), without a plant context."""
        return cable_wrenches_at(q, kinematics, group_joint, self._tables, tensions)

    def generalized_forces_at(
        self, q: np.ndarray, kinematics: tuple, group_joint: np.ndarray, group_on_path: np.ndarray, tensions
    ) -> np.ndarray:
        """−Lᵀf (model order) from q (model order) and the robot's kinematic tables
        (``CableRobot._kin``, ``_group_joint``, ``_group_on_path``), without a plant context."""
        return cable_generalized_forces_at(q, kinematics, group_joint, group_on_path, self._tables, tensions)

    def body_wrenches(self, context, tensions: np.ndarray) -> np.ndarray:
        """(n_groups, 6) wrenches [torque; force] of the tensions about each body origin
        (bodies in ``group_bodies``), world frame.

        Each segment pulls its two end points toward each other with its cable's tension;
        forces on world points (and pulleys) are dropped. Tensions ≤ 0 (or NaN) apply nothing.
        """
        X = self.group_poses(context)
        P, u, _, _ = self._geometry(X)
        return _cable_wrenches(
            P,
            u,
            self._point_group,
            self.segment_start_index,
            self.segment_end_index,
            self.segment_cable,
            np.ascontiguousarray(tensions, dtype=float),
            X,
        )
