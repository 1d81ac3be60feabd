"""Cable kinematics on a Drake plant context: lengths l = s1(q), the Jacobian L = ∂l/∂q,
segments and the wrenches a set of tensions applies (Drake velocity order), from the frozen
routing tables (:mod:`drake_cable.model.cable_tables`).

The geometry itself is the compiled kernels of :mod:`drake_cable.kernels.cables` (cable model,
swivel pulleys, forces); :class:`CableRouting` feeds them the body poses and point Jacobians of
a plant context (single queries and the tests' oracle), while the control tick and the cable
force system use the compiled joint-tree kinematics instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_cable.kernels.cables import (
    BODY_POINT,
    WORLD_POINT,
    _cable_wrenches,
    cable_geometry,
    cable_jacobian_rows,
)
from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian
from drake_cable.model.cable_tables import CableTables
from drake_cable.model.plant import PlantInfo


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
