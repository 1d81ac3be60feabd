"""Operational-space tracking: the PD law and the tracking target q̈_T (TCST 2023 §IV).

    e = x_d − x,   b = ẍ_d − J̇q̇ + K_d ė + K_p e                        (eq. for b)
    q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b,   J_W⁺ = W_q⁻¹ Jᵀ (J W_q⁻¹ Jᵀ)⁻¹    (eqs. for q̈_c, q̈_cN)

For a pose space (position + orientation) the orientation rows use rotation matrices, never
differences of Euler angles: e_o = log(R_d Rᵀ)^∨, the rotation vector taking the current
orientation R to the desired R_d in world axes; ė_o = ω_d − ω with ω = J_o q̇ the world angular
velocity; b_o = ω̇_d − J̇_o q̇ + K_d,o ė_o + K_p,o e_o (acceleration-level PD with its own gains).
The reference of a pose space is [p_d, rpy_d] with velocity [ṗ_d, ω_d] and acceleration
[p̈_d, ω̇_d], world frame (see :mod:`drake_cable.trajectories`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.rotations import rotation_error, rpy_to_rotation


def tracking_error(x: np.ndarray, R: np.ndarray | None, x_d: np.ndarray, pose: bool) -> np.ndarray:
    """e (r,): x_d − x, with the rotation-vector error for the orientation rows of a pose."""
    if not pose:
        return x_d - x
    e = np.empty(6)
    e[:3] = x_d[:3] - x[:3]
    e[3:] = rotation_error(rpy_to_rotation(x_d[3:6]), R)
    return e


def commanded_acceleration(terms, reference: np.ndarray, kp: np.ndarray, kd: np.ndarray, pose: bool):
    """(b, e): the PD operational acceleration b = ẍ_d − J̇q̇ + K_d ė + K_p e and the error e.

    Args:
        terms: the tick's model terms (x, R, J, Jdot_v, v).
        reference: (3r,) [x_d; ẋ_d; ẍ_d].
        kp, kd: (r,) diagonal gains [1/s², 1/s].
    """
    r = len(kp)
    x_d, xd_d, xdd_d = reference[:r], reference[r : 2 * r], reference[2 * r :]
    e = tracking_error(terms.x, terms.R, x_d, pose)
    e_dot = xd_d - terms.J @ terms.v
    return xdd_d - terms.Jdot_v + kd * e_dot + kp * e, e


@njit(cache=True)
def _inverse_gram(J, w_inv):
    """(J W⁻¹, (J W⁻¹ Jᵀ)⁻¹): the inverse by Cholesky, a pseudo-inverse if J loses rank."""
    JWi = J * w_inv
    G = JWi @ J.T
    r = G.shape[0]
    singular = False
    Lc = np.zeros((r, r))
    for i in range(r):  # Cholesky with a relative pivot test (no exception on singular G)
        for j in range(i + 1):
            acc = G[i, j]
            for k in range(j):
                acc -= Lc[i, k] * Lc[j, k]
            if i == j:
                if acc <= 1e-14 * G[i, i] or acc <= 0.0:
                    singular = True
                    break
                Lc[i, i] = np.sqrt(acc)
            else:
                Lc[i, j] = acc / Lc[j, j]
        if singular:
            break
    if singular:
        return JWi, np.linalg.pinv(G, rcond=1e-12)
    inv_L = np.linalg.inv(Lc)
    return JWi, inv_L.T @ inv_L


def weighted_pseudoinverse(J: np.ndarray, w_inv: np.ndarray) -> np.ndarray:
    """J_W⁺ = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹ for diagonal W = diag(1/w_inv); a pseudo-inverse replaces the
    inverse where JW⁻¹Jᵀ is singular (J loses rank)."""
    JWi, Ginv = _inverse_gram(np.ascontiguousarray(J), w_inv)
    return JWi.T @ Ginv


@njit(cache=True)
def _tracking_target(J, b, w_inv, d):
    JWi, G_inv = _inverse_gram(J, w_inv)
    Ginv = np.ascontiguousarray(G_inv)
    JWt = np.ascontiguousarray(JWi.T)
    base = JWt @ (Ginv @ b)
    Dbase = d * base
    return base + Dbase - JWt @ (Ginv @ (J @ Dbase))


def tracking_target(J: np.ndarray, b: np.ndarray, w_inv: np.ndarray, d: np.ndarray) -> np.ndarray:
    """q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b with D = diag(d)."""
    return _tracking_target(np.ascontiguousarray(J), np.ascontiguousarray(b), w_inv, np.ascontiguousarray(d))
