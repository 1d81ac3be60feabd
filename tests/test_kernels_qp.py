"""The EoM residual's hand-written product against numpy's: max |A_eq z − b_eq| ≤ 1e-12
relative to the largest term, NaN where an entry is NaN, and the finiteness check of z."""

import numpy as np

from drake_cable.kernels.qp import eom_residual, solution_check


def test_the_residual_loop_equals_the_numpy_product():
    rng = np.random.default_rng(41)
    for n, nz in [(4, 10), (12, 26), (7, 11)]:
        for _ in range(50):
            A = rng.standard_normal((n, nz)) * rng.uniform(0.1, 100.0)
            z = rng.standard_normal(nz)
            b = A @ z + 1e-6 * rng.standard_normal(n)
            ref = np.max(np.abs(A @ z - b))
            scale = np.max(np.abs(A) * np.abs(z)) * nz
            assert abs(eom_residual(A, b, z) - ref) <= 1e-12 * scale
            finite, residual = solution_check(A, b, z)
            assert finite and residual == eom_residual(A, b, z)
    b[1] = np.nan
    assert np.isnan(eom_residual(A, b, z))
    z[2] = np.inf
    finite, residual = solution_check(A, b, z)
    assert not finite and np.isnan(residual)
