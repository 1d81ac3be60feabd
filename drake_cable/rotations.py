"""Rotation helpers shared by the model, the trajectories and the tracking law.

Conventions: roll-pitch-yaw is R = Rz(yaw)·Ry(pitch)·Rx(roll) (Drake's ``RollPitchYaw`` and
CASPR's ``pose_euler_xyz`` extraction); rotation vectors are in world axes.
"""

from __future__ import annotations

import math

import numpy as np

#: Below this angle [rad] log(E)^∨ is taken as vee(E); above ``_NEAR_PI`` the axis comes from E's
#: symmetric part.
_SMALL_ANGLE = 1e-7
_NEAR_PI = math.pi - 1e-6


def _rpy_matrix(r: float, p: float, y: float) -> list:
    """Rz(y)·Ry(p)·Rx(r) as nested lists (Python floats)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def rpy_to_rotation(rpy) -> np.ndarray:
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), (3, 3), of rpy = (roll, pitch, yaw) [rad]."""
    r, p, y = (float(a) for a in rpy)
    return np.array(_rpy_matrix(r, p, y))


def rpy_to_rotations(rpy: np.ndarray) -> np.ndarray:
    """(N, 3, 3): :func:`rpy_to_rotation` of each row of rpy (N, 3), the same arithmetic."""
    rows = np.asarray(rpy, dtype=float).reshape(-1, 3).tolist()
    return np.array([_rpy_matrix(r, p, y) for r, p, y in rows]).reshape(len(rows), 3, 3)


def rotation_to_rpy(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) [rad] with R = Rz(yaw)·Ry(pitch)·Rx(roll), pitch ∈ [−π/2, π/2].

    roll = atan2(R32, R33), pitch = atan2(−R31, √(R11² + R21²)), yaw = atan2(R21, R11); at the
    gimbal lock (√(R11² + R21²) < 1e-6): yaw = 0 and roll = atan2(−R23, R22).
    """
    c = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], c)
    if c < 1e-6:
        return np.array([math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0])
    return np.array([math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])])


def axis_angle_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: rotation by ``angle`` [rad] about the unit vector ``axis``."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def rotation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Rotation vector e (world axes, |e| ≤ π) with exp([e]×) R = R_d, i.e. log(R_d Rᵀ)^∨."""
    E = R_d @ R.T
    c = max(-1.0, min(1.0, 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)))
    vee = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    angle = math.acos(c)
    if angle < _SMALL_ANGLE:
        return vee
    if angle < _NEAR_PI:
        return vee * (angle / math.sin(angle))
    # near π: the axis from the symmetric part S = cos θ I + (1 − cos θ) a aᵀ, its sign from vee
    S = 0.5 * (E + E.T)
    k = int(np.argmax(np.diag(S)))
    ak = math.sqrt(max((S[k, k] - c) / (1.0 - c), 0.0))
    axis = S[k] / ((1.0 - c) * ak)
    axis[k] = ak
    axis /= np.linalg.norm(axis)
    if axis @ vee < 0.0:
        axis = -axis
    return angle * axis


def rotation_errors(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(N, 3): :func:`rotation_error` of each pair of rows of R_d, R (N, 3, 3), bit for bit.

    The products R_d Rᵀ are one stacked ``matmul`` (numpy calls the same BLAS routine on each
    slice as on a single matrix), the elementwise steps are the same operations in the same
    order, and the angles come from :mod:`math` as in the single version; rows near θ = π or
    with non-finite entries go through :func:`rotation_error` itself."""
    N = len(R)
    if N == 0:
        return np.zeros((0, 3))
    E = np.matmul(R_d, np.swapaxes(R, 1, 2))
    trace_term = 0.5 * (E[:, 0, 0] + E[:, 1, 1] + E[:, 2, 2] - 1.0)
    vee = 0.5 * np.stack([E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], axis=1)
    out = np.empty((N, 3))
    for k, value in enumerate(trace_term.tolist()):
        if not (math.isfinite(value) and all(map(math.isfinite, vee[k].tolist()))):
            out[k] = rotation_error(R_d[k], R[k])
            continue
        angle = math.acos(max(-1.0, min(1.0, value)))
        if angle < _SMALL_ANGLE:
            out[k] = vee[k]
        elif angle < _NEAR_PI:
            out[k] = vee[k] * (angle / math.sin(angle))
        else:
            out[k] = rotation_error(R_d[k], R[k])
    return out
