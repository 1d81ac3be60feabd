"""The tracking kernels' hand-written loops (J W⁻¹ Jᵀ, the triangular inverse, G⁻¹ = L⁻ᵀ L⁻¹,
q̈_T, J q̇ and ‖e‖) against the numpy (BLAS/LAPACK) products they replaced, ≤ 1e-12 relative
to the largest entry, on the paper robots' operational Jacobians at random states."""

import math

import numpy as np
import pytest
from numba import njit

from drake_cable.kernels.tracking import (
    PLAIN,
    POSE,
    SUBSET,
    damped_inverse_gram,
    inverse_gram,
    track,
    tracking_data,
    tracking_error_into,
    tracking_target,
)
from tests.loop_checks import RTOL, assert_close


@njit
def inverse_gram_blas(J, w_inv):
    """The reference: G = J W⁻¹ Jᵀ by @, G⁻¹ from Cholesky and LAPACK's inverse."""
    JWi = J * w_inv
    G = JWi @ J.T
    Lc = np.linalg.cholesky(G)
    inv_L = np.linalg.inv(Lc)
    return JWi, np.ascontiguousarray(inv_L.T @ inv_L)


@njit
def damped_inverse_gram_blas(J, w_inv, delta2):
    JWi = J * w_inv
    G = JWi @ J.T
    r = G.shape[0]
    lam2 = delta2 * np.trace(G) / r
    for i in range(r):
        G[i, i] += lam2
    return JWi, np.ascontiguousarray(np.linalg.inv(G))


@njit
def tracking_target_blas(J, b, w_inv, d, delta2):
    """The reference: q̈_T = J_W⁺ b + (I − J_W⁺ J) D J_W⁺ b with @."""
    if delta2 > 0.0:
        JWi, G_inv = damped_inverse_gram_blas(J, w_inv, delta2)
    else:
        JWi, G_inv = inverse_gram_blas(J, w_inv)
    JWt = np.ascontiguousarray(JWi.T)
    base = JWt @ (G_inv @ b)
    Dbase = d * base
    return base + Dbase - JWt @ (G_inv @ (J @ Dbase))


@njit
def track_blas(kp, kd, mode, rows, axes, position_rows, w_inv, x, R, J, Jdot_v, v, reference, d, delta2):
    """The reference: (e, b, q̈_T, ‖e_p‖, ‖e_o‖) with @ and np.dot."""
    r = kp.shape[0]
    e = np.empty(r)
    tracking_error_into(x, R, reference[:r], mode, rows, axes, e)
    e_dot = reference[r : 2 * r] - J @ v
    b = reference[2 * r :] - Jdot_v + kd * e_dot + kp * e
    ep = e[position_rows]
    err_o = np.nan
    if rows.shape[0] > 0:
        eo = e[rows]
        err_o = math.sqrt(np.dot(eo, eo))
    return e, b, tracking_target_blas(J, b, w_inv, d, delta2), math.sqrt(np.dot(ep, ep)), err_o


def random_jacobians(robot, count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = robot.q_initial + 0.3 * rng.uniform(-1, 1, robot.n)
        v = rng.uniform(-1, 1, robot.n)
        yield rng, robot.tick_terms(q, v), v


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_the_inverse_gram_and_target_loops_equal_the_numpy_products(robots, name):
    robot = robots[name]
    for rng, terms, _ in random_jacobians(robot, 20, seed=21):
        J = np.ascontiguousarray(terms.J)
        w_inv = rng.uniform(0.5, 2.0, robot.n)
        b = rng.standard_normal(J.shape[0])
        d = rng.uniform(-1, 1, robot.n)
        JWi, G_inv = inverse_gram(J, w_inv)
        JWi_ref, G_inv_ref = inverse_gram_blas(J, w_inv)
        np.testing.assert_array_equal(JWi, JWi_ref)
        assert_close(G_inv, G_inv_ref)
        np.testing.assert_array_equal(G_inv, G_inv.T)
        for delta2 in (0.0, 1e-2):
            assert_close(
                tracking_target(J, b, w_inv, d, delta2), tracking_target_blas(J, b, w_inv, d, delta2)
            )
        assert_close(damped_inverse_gram(J, w_inv, 1e-2)[1], damped_inverse_gram_blas(J, w_inv, 1e-2)[1])


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_track_loops_equal_the_numpy_products(robots, name):
    robot = robots[name]
    space = robot.operational_space
    r = robot.r
    mode = POSE if space.is_pose else (SUBSET if space.has_orientation else PLAIN)
    rows = np.asarray(space.orientation_rows if space.has_orientation else [], dtype=np.int64)
    axes = np.asarray(space.orientation_axes if space.has_orientation else [], dtype=np.int64)
    position_rows = np.asarray(space.position_rows, dtype=np.int64)
    for rng, terms, v in random_jacobians(robot, 20, seed=22):
        kp, kd = rng.uniform(10, 100, r), rng.uniform(1, 20, r)
        w_inv = rng.uniform(0.5, 2.0, robot.n)
        d = rng.uniform(-1, 1, robot.n)
        reference = np.concatenate([terms.x + 0.01 * rng.standard_normal(r), rng.standard_normal(2 * r)])
        R = np.eye(3) if terms.R is None else np.ascontiguousarray(terms.R)
        for delta2 in (0.0, 1e-2):
            e, b, qdd = np.zeros(r), np.zeros(r), np.zeros(robot.n)
            td = tracking_data(kp, kd, mode, rows, axes, position_rows, w_inv, e, b, qdd, math.sqrt(delta2))
            err_p, err_o = track(td, terms.x, R, terms.J, terms.Jdot_v, v, reference, d)
            ref = track_blas(kp, kd, mode, rows, axes, position_rows, w_inv, terms.x, R, terms.J,
                             terms.Jdot_v, v, reference, d, delta2)  # fmt: skip
            np.testing.assert_array_equal(e, ref[0])
            assert_close(b, ref[1])
            assert_close(qdd, ref[2])
            assert abs(err_p - ref[3]) <= RTOL * ref[3]
            assert np.isnan(err_o) == (rows.shape[0] == 0)
            if rows.shape[0] > 0:
                assert abs(err_o - ref[4]) <= RTOL * ref[4]
