"""Small dense linear algebra for the control tick's kernels: matrix-vector products in a fixed
order and a thin SVD of the few-cables × few-coordinates cable Jacobians, where BLAS's and
LAPACK's calls and workspace cost more than the arithmetic.

``thin_svd`` is a one-sided (Hestenes) Jacobi SVD: plane rotations of the columns until every
pair is orthogonal to the rounding level (|aᵢᵀaⱼ| ≤ ε ‖aᵢ‖ ‖aⱼ‖), then σ = the column norms,
U = the normalised columns. It gives the singular values to high relative accuracy and the same
singular subspaces as ``np.linalg.svd`` (tests/test_kernels_small_linalg.py compares them);
matrices with both sides above :data:`JACOBI_MAX` go to LAPACK.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def mat_vec_into(A, x, out):
    """out = A x for the first out.shape[0] rows of A and x.shape[0] columns (sums left to
    right from 0: the tick's products with a fixed order, no BLAS call)."""
    for i in range(out.shape[0]):
        acc = 0.0
        for j in range(x.shape[0]):
            acc += A[i, j] * x[j]
        out[i] = acc


@njit(cache=True)
def add_into(out, x):
    """out += x, element by element (numpy's ``out += x``, without its per-call dispatch)."""
    for i in range(out.shape[0]):
        out[i] += x[i]


@njit(cache=True)
def add_scaled_into(out, w, x):
    """out += w·x, element by element, each product rounded before the sum (numpy's
    ``out += w * x``, without its temporary and per-call dispatch)."""
    for i in range(out.shape[0]):
        out[i] += w * x[i]


@njit(cache=True)
def mat_t_vec_into(A, x, out):
    """out = Aᵀ x for the first out.shape[0] columns of A and x.shape[0] rows (sums left to
    right from 0)."""
    for j in range(out.shape[0]):
        acc = 0.0
        for i in range(x.shape[0]):
            acc += A[i, j] * x[i]
        out[j] = acc


#: Matrices whose smaller side is at most this go to the Jacobi SVD.
JACOBI_MAX = 8

#: Sweeps before giving up (the rotations converge quadratically: 5-8 sweeps here).
MAX_SWEEPS = 60

_EPS = 2.220446049250313e-16


@njit(cache=True)
def _jacobi_tall(A):
    """(U (m, c), s (c,), Vt (c, c)) of A (m, c), m ≥ c, singular values descending."""
    m, c = A.shape
    W = A.copy()
    V = np.eye(c)
    for _ in range(MAX_SWEEPS):
        rotated = False
        for p in range(c - 1):
            for q in range(p + 1, c):
                alpha = 0.0  # ‖w_p‖², ‖w_q‖², w_pᵀ w_q
                beta = 0.0
                gamma = 0.0
                for i in range(m):
                    alpha += W[i, p] * W[i, p]
                    beta += W[i, q] * W[i, q]
                    gamma += W[i, p] * W[i, q]
                if gamma == 0.0 or abs(gamma) <= _EPS * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)  # the rotation that zeroes w_pᵀ w_q
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for i in range(m):  # [w_p w_q] ← [w_p w_q] [[c, s], [−s, c]]
                    wp = W[i, p]
                    wq = W[i, q]
                    W[i, p] = cs * wp - sn * wq
                    W[i, q] = sn * wp + cs * wq
                for i in range(c):  # the same rotation of V
                    vp = V[i, p]
                    vq = V[i, q]
                    V[i, p] = cs * vp - sn * vq
                    V[i, q] = sn * vp + cs * vq
        if not rotated:
            break
    s = np.empty(c)
    for k in range(c):  # σ_k = ‖w_k‖
        acc = 0.0
        for i in range(m):
            acc += W[i, k] * W[i, k]
        s[k] = math.sqrt(acc)
    order = np.argsort(-s)
    U = np.zeros((m, c))
    Vt = np.empty((c, c))
    s_sorted = np.empty(c)
    for kk in range(c):
        k = order[kk]
        s_sorted[kk] = s[k]
        if s[k] > 0.0:
            for i in range(m):  # u_k = w_k / σ_k
                U[i, kk] = W[i, k] / s[k]
        for i in range(c):
            Vt[kk, i] = V[i, k]
    return U, s_sorted, Vt


@njit(cache=True)
def thin_svd(A):
    """(U (m, k), s (k,), Vt (k, c)) with k = min(m, c): A = U diag(s) Vt, s descending, as
    ``np.linalg.svd(A, full_matrices=False)`` up to the signs of singular vector pairs (the
    columns of U for zero singular values are zero, not completed to an orthonormal basis)."""
    m, c = A.shape
    if min(m, c) > JACOBI_MAX:
        U, s, Vt = np.linalg.svd(A, full_matrices=False)
        return np.ascontiguousarray(U), s, np.ascontiguousarray(Vt)
    if m >= c:
        return _jacobi_tall(np.ascontiguousarray(A))
    V, s, Ut = _jacobi_tall(np.ascontiguousarray(A.T))
    return np.ascontiguousarray(Ut.T), s, np.ascontiguousarray(V.T)
