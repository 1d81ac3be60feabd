"""The reactive QP's arrays in one compiled call (see :mod:`drake_cable.control.qp`): the
dense data for every backend and, next to it, daqp's stacked form (simple bounds first, then
the EoM rows as equalities, then the active hard rows)."""

from __future__ import annotations

import numpy as np
from numba import njit

#: daqp's infinity: bounds beyond it are clipped to it.
BIG = 1e30


@njit(cache=True)
def _clip(value):
    if value > BIG:
        return BIG
    if value < -BIG:
        return -BIG
    return value


@njit(cache=True)
def assemble(
    M,
    B,
    C,
    G,
    a_min,
    a_max,
    qdd_T,
    qdd_A,
    alpha,
    beta,
    W_a,
    hard_A,
    hard_lower,
    k,
    H,
    c,
    A_eq,
    b_eq,
    lb,
    ub,
    A_in,
    lb_in,
    ub_in,
    active,
    A_daqp,
    upper,
    lower,
    sense,
):
    """Write one tick's QP: H = blkdiag((1 + β) I_n, α W_a), c = [−(q̈_T + β q̈_A); 0], the EoM
    rows [M, −B] z = −(C + G), the bounds a_min ≤ a ≤ a_max and the first ``k`` rows of
    ``hard_A`` (k, n) ≥ ``hard_lower`` as hard rows; then daqp's A (n + k rows), bounds and
    senses (equalities: 5). Unchanged entries of H (the off-diagonal zeros) are not written."""
    n = M.shape[0]
    na = B.shape[1]
    nz = n + na
    for i in range(n):
        H[i, i] = 1.0 + beta
    d = np.diag(alpha * W_a)
    for i in range(na):
        for j in range(na):
            H[n + i, n + j] = d[i, j]
    c[:n] = -(qdd_T + beta * qdd_A)
    A_eq[:, :n] = M
    A_eq[:, n:] = -B
    b_eq[:] = -(C + G)
    lb[n:] = a_min
    ub[n:] = a_max
    active[:] = False
    A_in[:] = 0.0
    lb_in[:] = -np.inf
    for i in range(k):
        A_in[i, :n] = hard_A[i]
        lb_in[i] = hard_lower[i]
        active[i] = True
    # daqp: bounds of z, then the n equalities, then the active hard rows
    A_daqp[:n] = A_eq
    for i in range(k):
        A_daqp[n + i] = A_in[i]
    for i in range(nz):
        upper[i] = _clip(ub[i])
        lower[i] = _clip(lb[i])
        sense[i] = 0
    for i in range(n):
        upper[nz + i] = _clip(b_eq[i])
        lower[nz + i] = _clip(b_eq[i])
        sense[nz + i] = 5
    for i in range(k):
        upper[nz + n + i] = _clip(min(ub_in[i], BIG))
        lower[nz + n + i] = _clip(max(lb_in[i], -BIG))
        sense[nz + n + i] = 0


@njit(cache=True)
def eom_residual(A_eq, b_eq, z):
    """max |M q̈ − B a + C + G| of a solution z [N or N·m]."""
    return np.max(np.abs(A_eq @ z - b_eq))


@njit(cache=True)
def all_finite(x):
    """Whether every entry of the 1-D array x is finite."""
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True
