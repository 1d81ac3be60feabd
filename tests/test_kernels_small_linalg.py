"""The one-sided Jacobi thin SVD against LAPACK's (``np.linalg.svd``): singular values to
≤ 1e-13 relative, the same singular subspaces and extreme singular vectors (up to sign), an
exact factorisation, on random and rank-deficient matrices of the tick's sizes and on the
paper robots' cable Jacobians."""

import numpy as np
import pytest
from numba import njit

from drake_cable.kernels.small_linalg import JACOBI_MAX, thin_svd


@njit
def lapack_svd(A):
    return np.linalg.svd(A, full_matrices=False)


def check_against_lapack(A, rtol=1e-13):
    U, s, Vt = thin_svd(A)
    U0, s0, Vt0 = lapack_svd(A)
    k = min(A.shape)
    assert U.shape == (A.shape[0], k) and s.shape == (k,) and Vt.shape == (k, A.shape[1])
    assert np.all(np.diff(s) <= 0.0)
    np.testing.assert_allclose(s, s0, rtol=rtol, atol=rtol * s0[0])
    np.testing.assert_allclose((U * s) @ Vt, A, rtol=0, atol=1e-14 * s0[0])
    rank = int(np.sum(s0 > 1e-12 * s0[0]))
    # the same range projector and, for simple extreme singular values, the same vectors up to sign
    np.testing.assert_allclose(U[:, :rank] @ U[:, :rank].T, U0[:, :rank] @ U0[:, :rank].T, atol=1e-13)
    for i in (0, rank - 1):
        gap = min(abs(s0[i] - s0[j]) for j in range(k) if j != i) / s0[0] if k > 1 else 1.0
        if gap > 1e-3:
            sign = np.sign(U[:, i] @ U0[:, i])
            np.testing.assert_allclose(sign * U[:, i], U0[:, i], atol=1e-13 / gap)
            np.testing.assert_allclose(sign * Vt[i], Vt0[i], atol=1e-13 / gap)


@pytest.mark.parametrize("shape", [(8, 6), (8, 3), (6, 4), (4, 3), (3, 4), (8, 12), (12, 10)])
def test_the_jacobi_svd_equals_lapack(shape):
    rng = np.random.default_rng(sum(shape))
    for _ in range(50):
        check_against_lapack(rng.standard_normal(shape))
    assert min(shape) <= JACOBI_MAX or shape == (12, 10)


def test_the_jacobi_svd_of_rank_deficient_and_graded_matrices():
    rng = np.random.default_rng(1)
    for _ in range(30):
        A = rng.standard_normal((8, 2)) @ rng.standard_normal((2, 6))  # rank 2
        U, s, _ = thin_svd(A)
        assert s[2] <= 1e-14 * s[0]
        check_against_lapack(A)
        B = rng.standard_normal((8, 6)) * np.logspace(0, -6, 6)  # graded columns
        check_against_lapack(B, rtol=1e-12)
    U, s, Vt = thin_svd(np.zeros((4, 3)))
    assert np.all(s == 0.0) and np.all(U == 0.0)


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_the_jacobi_svd_of_cable_jacobians(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = robot.q_initial + 0.3 * rng.uniform(-1, 1, robot.n)
        check_against_lapack(np.ascontiguousarray(robot.tick_terms(q, np.zeros(robot.n)).L))


def test_the_compiled_sums_are_numpys_bit_for_bit():
    """``add_into`` / ``add_scaled_into`` (the avoidance terms' combination) round like numpy's
    ``out += x`` and ``out += w * x``: each product first, then the sum."""
    from drake_cable.kernels.small_linalg import add_into, add_scaled_into

    rng = np.random.default_rng(12)
    for _ in range(200):
        n = int(rng.integers(1, 30))
        out, x = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8), rng.standard_normal(n)
        w = float(rng.uniform(-3.0, 3.0)) * 10.0 ** float(rng.integers(-12, 3))
        expected = out.copy()
        expected += w * x
        got = out.copy()
        add_scaled_into(got, w, x)
        assert np.array_equal(got, expected)
        expected += x
        add_into(got, x)
        assert np.array_equal(got, expected)
