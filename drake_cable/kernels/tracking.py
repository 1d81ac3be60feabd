"""Compiled operational-space tracking (TCST 2023 §IV): the tracking error with the
rotation-vector orientation rows, the PD operational acceleration b and the tracking target
q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b (see :mod:`drake_cable.control.tracking`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drake_cable.kernels.rotations import rotation_error, rotation_to_rpy, rpy_to_rotation
from drake_cable.kernels.small_linalg import mat_vec_into
from drake_cable.kernels.structs import define_struct, use_constructor

#: ``mode`` of :func:`tracking_error_into`: no orientation rows, a full pose, a subset of angles.
PLAIN, POSE, SUBSET = 0, 1, 2

#: One law's tracking data: gains kp, kd (r,), the orientation ``mode``, ``rows`` and ``axes``,
#: the position rows, W_q⁻¹ (n,), the outputs e, b (r,) and q̈_T (n,), and δ² of the damped
#: pseudo-inverse (0: the exact one).
TRACKING_FIELDS = [
    "kp",
    "kd",
    "mode",
    "rows",
    "axes",
    "position_rows",
    "w_inv",
    "e",
    "b",
    "qdd_T",
    "delta2",
]
TrackingDataType, TrackingData = define_struct("TrackingData", TRACKING_FIELDS, __name__)


@njit(cache=True)
def _new_tracking_data(*fields):
    """A TrackingData from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return TrackingData(*fields)


use_constructor(TrackingData, _new_tracking_data)


def tracking_data(kp, kd, mode, rows, axes, position_rows, w_inv, e, b, qdd_T, damping=0.0) -> TrackingData:
    """The bundle of :func:`track` for gains kp, kd (r,), writing into e, b (r,), q̈_T (n,);
    ``damping`` δ of the damped pseudo-inverse (0: the exact one)."""
    return TrackingData(
        np.ascontiguousarray(kp, dtype=float),
        np.ascontiguousarray(kd, dtype=float),
        int(mode),
        np.asarray(rows, dtype=np.int64),
        np.asarray(axes, dtype=np.int64),
        np.asarray(position_rows, dtype=np.int64),
        np.ascontiguousarray(w_inv, dtype=float),
        e,
        b,
        qdd_T,
        float(damping) ** 2,
    )


@njit(cache=True)
def weighted_gram(J, w_inv):
    """(J W⁻¹ (r, n), G = J W⁻¹ Jᵀ (r, r)), W⁻¹ = diag(w_inv)."""
    r, n = J.shape
    JWi = np.empty((r, n))
    for i in range(r):
        for k in range(n):
            JWi[i, k] = J[i, k] * w_inv[k]
    G = np.empty((r, r))
    for i in range(r):  # G = J W⁻¹ Jᵀ
        for j in range(r):
            acc = 0.0
            for k in range(n):
                acc += JWi[i, k] * J[j, k]
            G[i, j] = acc
    return JWi, G


@njit(cache=True)
def inverse_gram(J, w_inv):
    """(J W⁻¹, (J W⁻¹ Jᵀ)⁻¹): the inverse by Cholesky, a pseudo-inverse if J loses rank."""
    JWi, G = weighted_gram(J, w_inv)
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
    inv_L = np.zeros((r, r))  # L⁻¹ (lower triangular), by forward substitution per column
    for c in range(r):
        inv_L[c, c] = 1.0 / Lc[c, c]
        for i in range(c + 1, r):
            acc = 0.0
            for k in range(c, i):
                acc += Lc[i, k] * inv_L[k, c]
            inv_L[i, c] = -acc / Lc[i, i]
    G_inv = np.empty((r, r))
    for i in range(r):  # G⁻¹ = L⁻ᵀ L⁻¹
        for j in range(i + 1):
            acc = 0.0
            for k in range(i, r):
                acc += inv_L[k, i] * inv_L[k, j]
            G_inv[i, j] = acc
            G_inv[j, i] = acc
    return JWi, G_inv


@njit(cache=True)
def damped_inverse_gram(J, w_inv, delta2):
    """(J W⁻¹, (J W⁻¹ Jᵀ + λ² I)⁻¹), λ² = δ² tr(J W⁻¹ Jᵀ)/r (a pseudo-inverse if that is
    singular): the damped least-squares inverse of :mod:`drake_cable.control.tracking`."""
    JWi, G = weighted_gram(J, w_inv)
    r = G.shape[0]
    lam2 = delta2 * np.trace(G) / r
    for i in range(r):
        G[i, i] += lam2
    return JWi, np.linalg.pinv(G, rcond=1e-12) if lam2 <= 0.0 else np.linalg.inv(G)


@njit(cache=True)
def tracking_target(J, b, w_inv, d, delta2):
    """q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b, D = diag(d) (J, b, w_inv, d contiguous); with
    ``delta2`` = δ² > 0 the damped J_W⁺ (:func:`damped_inverse_gram`), else the exact one."""
    if delta2 > 0.0:
        JWi, G_inv = damped_inverse_gram(J, w_inv, delta2)
    else:
        JWi, G_inv = inverse_gram(J, w_inv)
    r, n = J.shape
    x = np.empty(r)
    mat_vec_into(G_inv, b, x)  # x = G⁻¹ b
    base = np.empty(n)
    Dbase = np.empty(n)
    for k in range(n):  # base = J_W⁺ b = (J W⁻¹)ᵀ x
        acc = 0.0
        for i in range(r):
            acc += JWi[i, k] * x[i]
        base[k] = acc
        Dbase[k] = d[k] * acc
    y = np.empty(r)
    mat_vec_into(J, Dbase, y)  # y = J D base
    mat_vec_into(G_inv, y, x)  # x = G⁻¹ y
    out = np.empty(n)
    for k in range(n):  # q̈_T = base + D base − (J W⁻¹)ᵀ x
        acc = 0.0
        for i in range(r):
            acc += JWi[i, k] * x[i]
        out[k] = base[k] + Dbase[k] - acc
    return out


@njit(cache=True)
def tracking_error_into(x, R, x_d, mode, rows, axes, e):
    """Write e = x_d − x into ``e`` (r,), the orientation rows as rotation vectors: ``mode``
    POSE (rows 3-5 are roll, pitch, yaw of R) or SUBSET (x's rows ``rows`` are the angles
    ``axes``, 0 roll, 1 pitch, 2 yaw); R (3, 3) is the oriented frame's world orientation."""
    r = x.shape[0]
    if mode == POSE:
        for i in range(3):
            e[i] = x_d[i] - x[i]
        e[3:6] = rotation_error(rpy_to_rotation(x_d[3], x_d[4], x_d[5]), R)
        return
    for i in range(r):
        e[i] = x_d[i] - x[i]
    if mode == SUBSET and rows.shape[0] > 0:
        angles = np.empty(3)
        rotation_to_rpy(R, angles)
        for k in range(rows.shape[0]):
            angles[axes[k]] = x_d[rows[k]]
        err = rotation_error(rpy_to_rotation(angles[0], angles[1], angles[2]), R)
        for k in range(rows.shape[0]):
            e[rows[k]] = err[axes[k]]


@njit(cache=True)
def track(td, x, R, J, Jdot_v, v, reference, d):
    """One tick's tracking with the bundle ``td`` (:data:`TrackingData`): e, b = ẍ_d − J̇q̇ +
    K_d ė + K_p e and q̈_T into ``td.e``, ``td.b``, ``td.qdd_T``. Returns (‖e_p‖, ‖e_o‖) of the
    position rows and the orientation rows (NaN without orientation rows)."""
    r = td.kp.shape[0]
    e, b = td.e, td.b
    tracking_error_into(x, R, reference[:r], td.mode, td.rows, td.axes, e)
    n = v.shape[0]
    for i in range(r):  # ė = ẋ_d − J q̇, b = ẍ_d − J̇q̇ + K_d ė + K_p e
        Jv = 0.0
        for k in range(n):
            Jv += J[i, k] * v[k]
        e_dot = reference[r + i] - Jv
        b[i] = reference[2 * r + i] - Jdot_v[i] + td.kd[i] * e_dot + td.kp[i] * e[i]
    td.qdd_T[:] = tracking_target(J, b, td.w_inv, d, td.delta2)
    err_p = 0.0  # ‖e_p‖², then ‖e_o‖²
    for i in td.position_rows:
        err_p += e[i] * e[i]
    err_o = np.nan
    if td.rows.shape[0] > 0:
        err_o = 0.0
        for i in td.rows:
            err_o += e[i] * e[i]
        err_o = math.sqrt(err_o)
    return math.sqrt(err_p), err_o
