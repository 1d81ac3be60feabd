"""Operational-space tracking: the PD law and the tracking target q̈_T (TCST 2023 §IV).

    e = x_d − x,   b = ẍ_d − J̇q̇ + K_d ė + K_p e                        (eq. for b)
    q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b,   J_W⁺ = W_q⁻¹ Jᵀ (J W_q⁻¹ Jᵀ)⁻¹    (eqs. for q̈_c, q̈_cN)

**Damped pseudo-inverse** (``ControllerSettings.pseudoinverse_damping`` δ > 0; ours, 0 in the
paper's scenarios): J_W⁺ = W_q⁻¹Jᵀ(J W_q⁻¹Jᵀ + λ²I)⁻¹ with λ² = δ² tr(J W_q⁻¹Jᵀ)/r, the damped
least squares of Nakamura & Hanafusa / Wampler. Near a singular pose (a straight arm whose tip
cannot move along itself) the exact inverse turns a small error along the lost direction into
huge joint accelerations; the damped one gives up that direction smoothly instead.

The orientation rows of x (roll, pitch, yaw, R = Rz·Ry·Rx) use rotation matrices, never
differences of Euler angles: e_o = log(R_d Rᵀ)^∨, the rotation vector taking the current
orientation R to the desired R_d in world axes; ė_o = ω_d − ω with ω = J_o q̇ the world angular
velocity; b_o = ω̇_d − J̇_o q̇ + K_d,o ė_o + K_p,o e_o (acceleration-level PD with its own gains).
The reference of the orientation rows is the angles with velocity ω_d and acceleration ω̇_d,
world frame (see :mod:`drake_cable.trajectories`).

**A subset of the orientation coordinates** (e.g. yaw only, or roll and yaw) means: the rows
of J are the world angular velocity about the selected angles' axes (roll ↔ world x, pitch ↔
y, yaw ↔ z) and the rotation about the other axes is left free. The desired orientation R_d
takes the reference's angles for the selected coordinates and the *current* orientation's
angles for the others, and the error rows are the selected components of log(R_d Rᵀ)^∨. For
yaw this is exact whatever the other angles (R_d = Rz(Δ)·R, e = Δ about z); a body that turns
about one fixed world axis (planar robots: yaw for x-y, roll for y-z, pitch for x-z while
|pitch| < π/2) is tracked exactly; for roll or pitch of a body that also turns about other axes
the selected rows are the world-axis components of the rotation that corrects that angle (a
projection, exact to first order about the identity).
"""

from __future__ import annotations

import numpy as np

from drake_cable.kernels.tracking import damped_inverse_gram, inverse_gram
from drake_cable.kernels.tracking import tracking_target as _tracking_target
from drake_cable.rotations import (
    rotation_error,
    rotation_errors,
    rotation_to_rpy,
    rpy_to_rotation,
    rpy_to_rotations,
)


def tracking_error(x: np.ndarray, R: np.ndarray | None, x_d: np.ndarray, orientation) -> np.ndarray:
    """e (r,): x_d − x, with the rotation-vector error for the orientation rows (module docstring).

    Args:
        x, x_d: (r,) current and desired operational coordinates.
        R: (3, 3) current world orientation of the oriented frame (None without orientation rows).
        orientation: False (no orientation rows), True (a pose: rows 3-5 are roll, pitch, yaw),
            or (rows, axes): the indices of x's orientation rows and the angle of each (0 roll,
            1 pitch, 2 yaw), as ``robot.operational_space.orientation_rows``/``.orientation_axes``.
    """
    if orientation is True:
        e = np.empty(6)
        e[:3] = x_d[:3] - x[:3]
        e[3:] = rotation_error(rpy_to_rotation(x_d[3:6]), R)
        return e
    if orientation is False or orientation is None or len(orientation[0]) == 0:
        return x_d - x
    rows, axes = orientation
    e = x_d - x
    angles = rotation_to_rpy(R)
    angles[axes] = x_d[rows]
    e[rows] = rotation_error(rpy_to_rotation(angles), R)[axes]
    return e


def tracking_errors(x: np.ndarray, R: np.ndarray | None, x_d: np.ndarray, orientation) -> np.ndarray:
    """(N, r): :func:`tracking_error` of each row of x, x_d (N, r) with R (N, 3, 3) (None
    without orientation rows), the same arithmetic; a pose's rotation rows in one batch
    (:func:`~drake_cable.rotations.rotation_errors`), a subset of angles row by row."""
    if orientation is False or orientation is None or (orientation is not True and len(orientation[0]) == 0):
        return x_d - x
    if orientation is True:
        e = np.empty((len(x), 6))
        e[:, :3] = x_d[:, :3] - x[:, :3]
        e[:, 3:] = rotation_errors(rpy_to_rotations(x_d[:, 3:6]), R)
        return e
    return np.array([tracking_error(x[k], R[k], x_d[k], orientation) for k in range(len(x))]).reshape(x.shape)


def commanded_acceleration(terms, reference: np.ndarray, kp: np.ndarray, kd: np.ndarray, orientation):
    """(b, e): the PD operational acceleration b = ẍ_d − J̇q̇ + K_d ė + K_p e and the error e.

    Args:
        terms: the tick's model terms (x, R, J, Jdot_v, v).
        reference: (3r,) [x_d; ẋ_d; ẍ_d].
        kp, kd: (r,) diagonal gains [1/s², 1/s].
        orientation: the orientation rows, as for :func:`tracking_error`.
    """
    r = len(kp)
    x_d, xd_d, xdd_d = reference[:r], reference[r : 2 * r], reference[2 * r :]
    e = tracking_error(terms.x, terms.R, x_d, orientation)
    e_dot = xd_d - terms.J @ terms.v
    return xdd_d - terms.Jdot_v + kd * e_dot + kp * e, e


def weighted_pseudoinverse(J: np.ndarray, w_inv: np.ndarray, damping: float = 0.0) -> np.ndarray:
    """J_W⁺ = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹ for diagonal W = diag(1/w_inv); a pseudo-inverse replaces the
    inverse where JW⁻¹Jᵀ is singular (J loses rank). ``damping`` δ > 0: the damped inverse
    W⁻¹Jᵀ(JW⁻¹Jᵀ + λ²I)⁻¹, λ² = δ² tr(JW⁻¹Jᵀ)/r (module docstring)."""
    if damping > 0.0:
        JWi, Ginv = damped_inverse_gram(np.ascontiguousarray(J), w_inv, damping * damping)
    else:
        JWi, Ginv = inverse_gram(np.ascontiguousarray(J), w_inv)
    return JWi.T @ Ginv


def tracking_target(
    J: np.ndarray, b: np.ndarray, w_inv: np.ndarray, d: np.ndarray, damping: float = 0.0
) -> np.ndarray:
    """q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b with D = diag(d) (TCST 2023 eqs. (20), (22), (23));
    ``damping`` δ > 0: with the damped J_W⁺ of the module docstring."""
    return _tracking_target(
        np.ascontiguousarray(J),
        np.ascontiguousarray(b),
        w_inv,
        np.ascontiguousarray(d),
        damping * damping,
    )
