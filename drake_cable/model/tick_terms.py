"""`TickTerms`: everything one control tick needs from the model, at one (q, v)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TickTerms:
    """Everything one control tick needs, at one (q, v), model order.

    Attributes:
        q, v: (n,) joint positions and velocities (rad or m, rad/s or m/s).
        M: (n, n) mass matrix. C: (n,) Coriolis/centrifugal term C(q, q̇)q̇. G: (n,) gravity.
        L: (m, n) cable Jacobian ∂l/∂q. lengths: (m,) cable lengths [m].
        B: (n, m+p) actuation matrix [−Lᵀ, A].
        x: (r,) operational coordinates; J: (r, n); Jdot_v: (r,) = J̇q̇. The orientation rows
            of J and Jdot_v are world angular velocity / acceleration components.
        R: (3, 3) world orientation of the oriented frame (spaces with orientation rows), else
            None.
        cable_segments: (S, 2, 3) world end points (base end first) of every cable segment.
        segment_cable: (S,) cable index of each segment.
        cable_points: (N, 3) world positions of the attachment points (pulley slots hold the
            leaving point A).
        cable_point_jacobians: (N, 3, n) translational Jacobians of the attachment points
            (zero for world and pulley points).
        link_segments: (k, 2, 3) world end points of the configured body segments.
        joint_axes: (n, 3) world axes of the joints. joint_points: (n, 3) their world points.
        buffers: the same arrays (and scratch) bundled for the compiled tick
            (:data:`drake_cable.kernels.tick.TickBuffers`); x_drake: (2n,) the state in
            Drake's order, as last set on the robot's plant context.
        static: the robot's tables for the compiled tick
            (:data:`drake_cable.kernels.tick.TickStatic`), what ``kinematics`` takes first.
        kinematics: the compiled entry point of :func:`drake_cable.kernels.tick.tick_kinematics`
            for this workspace's own ``buffers``, ``q`` and ``v`` (no numba dispatch per tick;
            see :mod:`drake_cable.kernels.entry`). ``q`` and ``v`` are the workspace's arrays:
            :meth:`~drake_cable.model.robot.CableRobot.update_tick_terms` copies into them, so
            their types never change and the compiled entry points bound to them stay valid.
        cables_finite: whether the cable lengths and L are finite (the cable geometry is
            defined at q).
    """

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    L: np.ndarray
    lengths: np.ndarray
    B: np.ndarray
    x: np.ndarray
    J: np.ndarray
    Jdot_v: np.ndarray
    R: np.ndarray | None
    cable_segments: np.ndarray
    segment_cable: np.ndarray
    cable_points: np.ndarray
    cable_point_jacobians: np.ndarray
    link_segments: np.ndarray
    joint_axes: np.ndarray
    joint_points: np.ndarray
    buffers: object = field(default=None, repr=False, compare=False)
    x_drake: np.ndarray | None = field(default=None, repr=False, compare=False)
    kinematics: object = field(default=None, repr=False, compare=False)
    static: object = field(default=None, repr=False, compare=False)
    cables_finite: bool = True
