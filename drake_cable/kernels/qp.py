"""The reactive QP's arrays in one compiled call (see :mod:`drake_cable.control.qp`): the
dense data for every backend and, next to it, daqp's stacked form (simple bounds first, then
the EoM rows as equalities, then the active hard rows)."""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.kernels.structs import define_struct, use_constructor

#: daqp's infinity: bounds beyond it are clipped to it.
BIG = 1e30


@njit(cache=True)
def _clip(value):
    if value > BIG:
        return BIG
    if value < -BIG:
        return -BIG
    return value


#: One QP's arrays: the dense data (H, c, A_eq, b_eq, lb, ub, A_in, lb_in, ub_in, active), the
#: tick's hard rows (hard_A, hard_lower) and daqp's stacked form (A_daqp, upper, lower, sense).
QP_FIELDS = [
    "H",
    "c",
    "A_eq",
    "b_eq",
    "lb",
    "ub",
    "A_in",
    "lb_in",
    "ub_in",
    "active",
    "hard_A",
    "hard_lower",
    "A_daqp",
    "upper",
    "lower",
    "sense",
]
QPArraysType, QPArrays = define_struct("QPArrays", QP_FIELDS, __name__)


@njit(cache=True)
def _new_qp_arrays(*fields):
    """A QPArrays from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return QPArrays(*fields)


use_constructor(QPArrays, _new_qp_arrays)


@njit(cache=True)
def assemble(qa, M, B, C, G, a_min, a_max, qdd_T, qdd_A, alpha, beta, W_a, k):
    """Write one tick's QP into ``qa`` (:data:`QPArrays`): H = blkdiag((1 + β) I_n, α W_a),
    c = [−(q̈_T + β q̈_A); 0], the EoM rows [M, −B] z = −(C + G), the bounds a_min ≤ a ≤ a_max
    and the first ``k`` rows of ``qa.hard_A`` ≥ ``qa.hard_lower`` as hard rows; then daqp's A
    (n + k rows), bounds and senses (equalities: 5). The off-diagonal zeros of H stay."""
    n = M.shape[0]
    na = B.shape[1]
    nz = n + na
    H, c, A_eq, b_eq = qa.H, qa.c, qa.A_eq, qa.b_eq
    for i in range(n):
        H[i, i] = 1.0 + beta
        c[i] = -(qdd_T[i] + beta * qdd_A[i])
        b_eq[i] = -(C[i] + G[i])
        for j in range(n):
            A_eq[i, j] = M[i, j]
        for j in range(na):
            A_eq[i, n + j] = -B[i, j]
    for i in range(na):
        H[n + i, n + i] = alpha * W_a[i]
        qa.lb[n + i] = a_min[i]
        qa.ub[n + i] = a_max[i]
    A_in, lb_in, active = qa.A_in, qa.lb_in, qa.active
    A_in[:] = 0.0
    lb_in[:] = -np.inf
    active[:] = False
    for i in range(k):
        for j in range(n):
            A_in[i, j] = qa.hard_A[i, j]
        lb_in[i] = qa.hard_lower[i]
        active[i] = True
    # daqp: bounds of z, then the n equalities, then the active hard rows
    A_d, upper, lower, sense = qa.A_daqp, qa.upper, qa.lower, qa.sense
    for i in range(n):
        for j in range(nz):
            A_d[i, j] = A_eq[i, j]
    for i in range(k):
        for j in range(nz):
            A_d[n + i, j] = A_in[i, j]
    for i in range(nz):
        upper[i] = _clip(qa.ub[i])
        lower[i] = _clip(qa.lb[i])
        sense[i] = 0
    for i in range(n):
        upper[nz + i] = _clip(b_eq[i])
        lower[nz + i] = _clip(b_eq[i])
        sense[nz + i] = 5
    for i in range(k):
        upper[nz + n + i] = _clip(qa.ub_in[i])
        lower[nz + n + i] = _clip(lb_in[i])
        sense[nz + n + i] = 0


@njit(cache=True)
def solution_check(A_eq, b_eq, z):
    """(z finite, max |M q̈ − B a + C + G| of z [N or N·m])."""
    for i in range(z.shape[0]):
        if not np.isfinite(z[i]):
            return False, np.nan
    worst = 0.0
    for i in range(A_eq.shape[0]):  # max |A_eq z − b_eq|
        acc = 0.0
        for j in range(A_eq.shape[1]):
            acc += A_eq[i, j] * z[j]
        gap = abs(acc - b_eq[i])
        if gap > worst or gap != gap:  # NaN propagates, as np.max does
            worst = gap
    return True, worst


@njit(cache=True)
def eom_residual(A_eq, b_eq, z):
    """max |M q̈ − B a + C + G| of a solution z [N or N·m]."""
    return solution_check(A_eq, b_eq, z)[1]


@njit(cache=True)
def all_finite3(a, b, c):
    """Whether every entry of the 1-D arrays a, b and c is finite (one call for a tick's inputs)."""
    return all_finite(a) and all_finite(b) and all_finite(c)


@njit(cache=True)
def all_finite(x):
    """Whether every entry of the 1-D array x is finite."""
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True
