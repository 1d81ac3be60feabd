"""The pulley exit Jacobian reuses one perturbed copy of B: the same central differences as
with fresh copies, bit for bit."""

import numpy as np
from numba import njit

from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian, pulley_exit_point


@njit
def exit_jacobian_with_copies(F, a, R, B):
    """The reference: the central differences with two fresh copies of B per axis."""
    J = np.empty((3, 3))
    h = 1e-6
    for k in range(3):
        Bp = B.copy()
        Bm = B.copy()
        Bp[k] += h
        Bm[k] -= h
        p = pulley_exit_point(F, a, R, Bp)
        m = pulley_exit_point(F, a, R, Bm)
        for r in range(3):
            J[r, k] = (p[r] - m[r]) / (2.0 * h)
    return J


def test_the_exit_jacobian_is_the_same_central_differences():
    rng = np.random.default_rng(0)
    for _ in range(200):
        F = rng.uniform(-1, 1, 3)
        a = rng.standard_normal(3)
        a /= np.linalg.norm(a)
        B = F + rng.uniform(-1, 1, 3)
        R = rng.uniform(0.005, 0.05)
        J = pulley_exit_jacobian(F, a, R, B)
        np.testing.assert_array_equal(J, exit_jacobian_with_copies(F, a, R, B))
        assert np.all(np.isfinite(J)) and np.any(J != 0.0)
