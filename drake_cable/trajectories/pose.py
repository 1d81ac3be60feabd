"""Pose trajectories: a position trajectory with an orientation path about a world axis
(docs/trajectories.md); the velocity rows are world angular velocity."""

from __future__ import annotations

import math

import numpy as np

from drake_cable import rotations
from drake_cable.errors import TrajectoryError
from drake_cable.trajectories.base import (
    TWO_PI,
    Trajectory,
    check_array,
    check_positive,
    check_scalar,
    quintic_time_scaling,
)

# --------------------------------------------------------------------------- orientation


def rpy_to_rotation(rpy) -> np.ndarray:
    """R = Rz(yaw)·Ry(pitch)·Rx(roll) (3, 3) of rpy = (roll, pitch, yaw) [rad] (Drake RollPitchYaw)."""
    return rotations.rpy_to_rotation(check_array(rpy, "rpy", (3,)))


def rotation_to_rpy(R) -> np.ndarray:
    """(roll, pitch, yaw) [rad] with R = Rz(yaw)·Ry(pitch)·Rx(roll), pitch ∈ [−π/2, π/2].

    At the gimbal lock (√(R11² + R21²) < 1e-6): yaw = 0, roll = atan2(−R23, R22).
    """
    return rotations.rotation_to_rpy(check_array(R, "R", (3, 3)))


class OrientationReference:
    """An orientation reference in time: :meth:`at` gives (R_d (3, 3), ω_W (3,), ω̇_W (3,)) at
    time t of a trajectory lasting T [s] (world frame, rad/s, rad/s²). Implemented by
    :class:`OrientationPath` (a shape's orientation, on the shape's time scaling) and
    :class:`~drake_cable.trajectories.samples.SampledOrientation` (angles given in time)."""

    def at(self, t: float, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError


class OrientationPath(OrientationReference):
    """R_d(σ) = Rot_W(axis, φ(σ)) · R0 with φ(σ) = amplitude·sin(2π·cycles·σ); ω_W = axis·φ̇, ω̇_W = axis·φ̈.
    axis is a world unit vector (normalise input; zero → error). amplitude [rad] may be 0 (constant orientation).

    Args:
        R0: (3, 3) start orientation R_WE (a rotation matrix, checked to 1e-6).
        axis: (3,) world rotation axis, normalised here. amplitude: [rad]. cycles: > 0.
    """

    def __init__(self, R0, axis=(0, 0, 1), amplitude=0.0, cycles=1.0):
        R0 = check_array(R0, "R0", (3, 3))
        if not np.allclose(R0.T @ R0, np.eye(3), atol=1e-6) or np.linalg.det(R0) < 0.0:
            raise TrajectoryError("R0 must be a rotation matrix (orthonormal, det = +1)")
        axis = check_array(axis, "axis", (3,))
        norm = float(np.linalg.norm(axis))
        if norm < 1e-12:
            raise TrajectoryError(f"axis must be non-zero, got {axis.tolist()}")
        self.R0 = R0
        self.axis = axis / norm
        self.amplitude = check_scalar(amplitude, "amplitude")
        self.cycles = check_positive(cycles, "cycles")

    def angle(self, sigma) -> tuple[float, float, float]:
        """(φ, dφ/dσ, d²φ/dσ²) [rad] at σ."""
        k = TWO_PI * self.cycles
        a = k * check_scalar(sigma, "sigma")
        return (
            self.amplitude * math.sin(a),
            self.amplitude * k * math.cos(a),
            -self.amplitude * k * k * math.sin(a),
        )

    def rotation(self, sigma) -> np.ndarray:
        """R_d(σ) (3, 3)."""
        return rotations.axis_angle_rotation(self.axis, self.angle(sigma)[0]) @ self.R0

    def at(self, t, duration):
        """(R_d, ω_W, ω̇_W) at σ = s(t/T): ω_W = axis·φ'(σ)·ṡ, ω̇_W = axis·(φ''(σ)·ṡ² + φ'(σ)·s̈)."""
        s, ds, dds = quintic_time_scaling(t, duration)
        _, dphi, ddphi = self.angle(s)
        axis = self.axis
        return self.rotation(s), axis * (dphi * ds), axis * (ddphi * ds * ds + dphi * dds)


class PoseTrajectory(Trajectory):
    """Position from a 3-D trajectory, orientation from an :class:`OrientationReference` (an
    OrientationPath shares the position's time scaling: σ(t) = s(t/T) with T = position.duration).

    ``evaluate`` returns x = [p, rpy(R_d)], ẋ = [ṗ, ω_W], ẍ = [p̈, ω̇_W] with ω_W = axis·φ'(σ)·ṡ and
    ω̇_W = axis·(φ''(σ)·ṡ² + φ'(σ)·s̈) (world frame, [rad/s], [rad/s²]).
    """

    def __init__(self, position: Trajectory, orientation: OrientationReference):
        if not isinstance(position, Trajectory) or position.dimension != 3:
            raise TrajectoryError("position must be a 3-D Trajectory")
        if not isinstance(orientation, OrientationReference):
            raise TrajectoryError(
                f"orientation must be an OrientationReference (e.g. an OrientationPath), got {type(orientation).__name__}"
            )
        self.position = position
        self.orientation = orientation
        self.duration = position.duration
        self.dimension = 6
        self.is_pose = True

    def _evaluate(self, t):
        p, dp, ddp = self.position.evaluate(t)
        R, w, dw = self.orientation.at(t, self.duration)
        return np.concatenate([p, rotation_to_rpy(R)]), np.concatenate([dp, w]), np.concatenate([ddp, dw])
