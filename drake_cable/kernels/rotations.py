"""Compiled rotation helpers for the control tick, the same arithmetic as
:mod:`drake_cable.rotations` (R = Rz(yaw)·Ry(pitch)·Rx(roll); rotation vectors in world axes).

One difference: ``rotation_to_rpy`` takes √(R11² + R21²) from the C library's ``hypot``, which
differs from Python's ``math.hypot`` in the last bit for some inputs; the tick uses it only for
the orientation rows of x (and, for a space with a subset of the angles, the angles it keeps).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def rpy_to_rotation(r, p, y):
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), (3, 3) [rad]."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    R = np.empty((3, 3))
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr
    return R


@njit(cache=True)
def rotation_to_rpy(R, out):
    """Write (roll, pitch, yaw) of R into ``out`` (3,), pitch ∈ [−π/2, π/2]; at the gimbal lock
    (√(R11² + R21²) < 1e-6) yaw = 0 and roll = atan2(−R23, R22)."""
    c = math.hypot(R[0, 0], R[1, 0])
    out[1] = math.atan2(-R[2, 0], c)
    if c < 1e-6:
        out[0] = math.atan2(-R[1, 2], R[1, 1])
        out[2] = 0.0
    else:
        out[0] = math.atan2(R[2, 1], R[2, 2])
        out[2] = math.atan2(R[1, 0], R[0, 0])


@njit(cache=True)
def rotation_error(R_d, R):
    """Rotation vector e (3,) (world axes, |e| ≤ π) with exp([e]×) R = R_d, i.e. log(R_d Rᵀ)^∨."""
    E = R_d @ R.T
    c = max(-1.0, min(1.0, 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)))
    vee = np.empty(3)
    vee[0] = 0.5 * (E[2, 1] - E[1, 2])
    vee[1] = 0.5 * (E[0, 2] - E[2, 0])
    vee[2] = 0.5 * (E[1, 0] - E[0, 1])
    angle = math.acos(c)
    if angle < 1e-7:
        return vee
    if angle < math.pi - 1e-6:
        return vee * (angle / math.sin(angle))
    # near π: the axis from the symmetric part S = cos θ I + (1 − cos θ) a aᵀ, its sign from vee
    S = 0.5 * (E + E.T)
    k = 0
    for i in range(1, 3):
        if S[i, i] > S[k, k]:
            k = i
    ak = math.sqrt(max((S[k, k] - c) / (1.0 - c), 0.0))
    axis = S[k] / ((1.0 - c) * ak)
    axis[k] = ak
    axis /= np.sqrt(np.dot(axis, axis))
    if np.dot(axis, vee) < 0.0:
        axis = -axis
    return angle * axis
