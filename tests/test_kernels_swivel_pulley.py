"""The pulley exit Jacobian is the analytic derivative of the leaving point: it agrees with
Richardson-extrapolated central differences of :func:`pulley_exit_point` (error O(h⁴)), is NaN
where the geometry is undefined, and moves the point as a small step of B does."""

import numpy as np

from drake_cable.kernels.swivel_pulley import pulley_exit_jacobian, pulley_exit_point


def _exit_point(F, a, R, B):
    return np.array(pulley_exit_point(F, a, R, B)[:3])


def _richardson_jacobian(F, a, R, B, h=1e-4):
    """Central differences at h and h/2, extrapolated: truncation error O(h⁴) ≈ 1e-10 here."""

    def central(step):
        J = np.empty((3, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = step
            J[:, k] = (_exit_point(F, a, R, B + e) - _exit_point(F, a, R, B - e)) / (2.0 * step)
        return J

    return (4.0 * central(h / 2.0) - central(h)) / 3.0


def _random_pulley(rng):
    F = rng.uniform(-1, 1, 3)
    a = rng.standard_normal(3)
    a /= np.linalg.norm(a)
    B = F + rng.uniform(-1, 1, 3)
    return F, a, rng.uniform(0.005, 0.05), B


def test_the_exit_jacobian_is_the_derivative_of_the_exit_point():
    rng = np.random.default_rng(0)
    for _ in range(300):
        F, a, R, B = _random_pulley(rng)
        J = pulley_exit_jacobian(F, a, R, B)
        reference = _richardson_jacobian(F, a, R, B)
        assert np.all(np.isfinite(J)) and np.any(J != 0.0)
        np.testing.assert_allclose(J, reference, rtol=0, atol=1e-8 * np.abs(reference).max())


def test_a_small_step_of_b_moves_the_exit_point_by_the_jacobian():
    rng = np.random.default_rng(1)
    F, a, R, B = _random_pulley(rng)
    step = 1e-7 * rng.standard_normal(3)
    moved = _exit_point(F, a, R, B + step) - _exit_point(F, a, R, B)
    np.testing.assert_allclose(pulley_exit_jacobian(F, a, R, B) @ step, moved, atol=1e-13)


def test_the_exit_jacobian_is_nan_where_the_geometry_is_undefined():
    F, a, R = np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.05
    on_axis = np.array([0.0, 0.0, 0.7])
    inside = np.array([0.06, 0.0, 0.0])  # |B − C| = 0.01 < R
    for B in (on_axis, inside):
        assert np.all(np.isnan(pulley_exit_jacobian(F, a, R, B)))
        assert np.isnan(pulley_exit_point(F, a, R, B)[0])
