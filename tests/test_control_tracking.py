"""Tracking law: rotation error, weighted pseudo-inverse and the null-space term."""

import numpy as np
import pytest

from drake_cable.control.tracking import (
    tracking_error,
    tracking_errors,
    tracking_target,
    weighted_pseudoinverse,
)
from drake_cable.rotations import (
    axis_angle_rotation,
    rotation_error,
    rotation_errors,
    rotation_to_rpy,
    rpy_to_rotation,
    rpy_to_rotations,
)


@pytest.mark.parametrize("angle", [1e-9, 1e-3, 0.5, 2.0, np.pi - 1e-4, np.pi - 1e-8])
def test_rotation_error_recovers_the_rotation_vector(angle):
    rng = np.random.default_rng(0)
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    R = rpy_to_rotation(rng.uniform(-1, 1, 3))
    R_d = axis_angle_rotation(axis, angle) @ R
    e = rotation_error(R_d, R)
    np.testing.assert_allclose(e, angle * axis, atol=1e-6 * max(1.0, angle))
    np.testing.assert_allclose(
        axis_angle_rotation(e / np.linalg.norm(e), np.linalg.norm(e)) @ R, R_d, atol=1e-6
    )


def test_rpy_round_trip_matches_drake():
    from pydrake.math import RollPitchYaw

    rpy = np.array([0.3, -0.4, 2.0])
    R = rpy_to_rotation(rpy)
    np.testing.assert_allclose(R, RollPitchYaw(rpy).ToRotationMatrix().matrix(), atol=1e-14)
    np.testing.assert_allclose(rotation_to_rpy(R), rpy, atol=1e-12)


def test_weighted_pseudoinverse_and_null_space_term():
    rng = np.random.default_rng(1)
    J = rng.standard_normal((3, 6))
    w_inv = rng.uniform(0.5, 2.0, 6)
    Jp = weighted_pseudoinverse(J, w_inv)
    np.testing.assert_allclose(J @ Jp, np.eye(3), atol=1e-12)
    # J_W⁺ minimises ‖q̈‖_W: it equals W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹
    np.testing.assert_allclose(Jp, np.diag(w_inv) @ J.T @ np.linalg.inv(J @ np.diag(w_inv) @ J.T), atol=1e-12)
    b = rng.standard_normal(3)
    d = rng.standard_normal(6)
    qdd = tracking_target(J, b, w_inv, d)
    # the D term lives in the null space: J q̈_T = b whatever D
    np.testing.assert_allclose(J @ qdd, b, atol=1e-12)
    np.testing.assert_allclose(tracking_target(J, b, w_inv, np.zeros(6)), Jp @ b, atol=1e-12)
    assert np.linalg.norm(qdd - Jp @ b) > 1e-3  # and it does change the solution


def test_the_damped_pseudoinverse_is_damped_least_squares():
    rng = np.random.default_rng(2)
    J = rng.standard_normal((3, 6))
    w_inv = rng.uniform(0.5, 2.0, 6)
    delta = 0.05
    W = np.diag(w_inv)
    lam2 = delta**2 * np.trace(J @ W @ J.T) / 3
    expected = W @ J.T @ np.linalg.inv(J @ W @ J.T + lam2 * np.eye(3))
    np.testing.assert_allclose(weighted_pseudoinverse(J, w_inv, delta), expected, atol=1e-12)
    b, d = rng.standard_normal(3), rng.standard_normal(6)
    base = expected @ b
    np.testing.assert_allclose(
        tracking_target(J, b, w_inv, d, delta), base + d * base - expected @ (J @ (d * base)), atol=1e-12
    )
    assert np.array_equal(tracking_target(J, b, w_inv, d, 0.0), tracking_target(J, b, w_inv, d))


def test_near_a_singularity_the_damped_target_stays_bounded():
    # a straight arm: the tip can barely move along x; a small x error must not become a huge q̈
    J = np.array([[1e-6, 1e-6, 0.0], [0.5, 0.3, 0.1], [0.0, 0.2, 0.4]])
    b = np.array([1e-3, 0.0, 0.0])
    exact = tracking_target(J, b, np.ones(3), np.zeros(3))
    damped = tracking_target(J, b, np.ones(3), np.zeros(3), 0.05)
    assert np.linalg.norm(exact) > 100.0
    assert np.linalg.norm(damped) < 1e-2


def test_pseudoinverse_of_a_rank_deficient_jacobian_is_finite():
    J = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    Jp = weighted_pseudoinverse(J, np.ones(3))
    assert np.all(np.isfinite(Jp))
    np.testing.assert_allclose(J @ Jp @ J, J, atol=1e-9)


def test_orientation_rows_generalise_the_pose_error():
    rng = np.random.default_rng(2)
    for _ in range(20):
        R = rpy_to_rotation(rng.uniform(-1.2, 1.2, 3))
        x = np.concatenate([rng.uniform(-1, 1, 3), rotation_to_rpy(R)])
        x_d = x + rng.uniform(-0.3, 0.3, 6)
        pose = tracking_error(x, R, x_d, True)
        rows = (np.array([3, 4, 5]), np.array([0, 1, 2]))
        np.testing.assert_allclose(tracking_error(x, R, x_d, rows), pose, atol=1e-15)
        # orientation only, angles in their own rows
        np.testing.assert_allclose(
            tracking_error(x[3:], R, x_d[3:], (np.arange(3), np.arange(3))), pose[3:], atol=1e-15
        )
        np.testing.assert_array_equal(tracking_error(x[:3], None, x_d[:3], False), x_d[:3] - x[:3])


def test_a_yaw_row_is_the_exact_yaw_error_whatever_the_other_angles():
    rng = np.random.default_rng(3)
    for _ in range(20):
        rpy = rng.uniform(-1.4, 1.4, 3)
        R = rpy_to_rotation(rpy)
        delta = rng.uniform(-2.0, 2.0)
        e = tracking_error(
            np.array([0.5, rpy[2]]), R, np.array([0.7, rpy[2] + delta]), (np.array([1]), np.array([2]))
        )
        np.testing.assert_allclose(e, [0.2, delta], atol=1e-12)


def test_a_planar_body_is_tracked_exactly_about_its_axis():
    for theta, target in [(0.3, -0.4), (-1.0, 0.5), (1.2, 1.5)]:
        R = rpy_to_rotation([0.0, theta, 0.0])  # turns about world y only
        e = tracking_error(np.array([theta]), R, np.array([target]), (np.array([0]), np.array([1])))
        np.testing.assert_allclose(e, [target - theta], atol=1e-12)


def _rotation_pairs(seed=5):
    """Pairs (R_d, R) at angles from 0 to π, including the near-π branch and a NaN row."""
    rng = np.random.default_rng(seed)
    R_d, R = [], []
    for angle in [0.0, 1e-9, 1e-4, 0.3, 1.0, 2.5, np.pi - 1e-3, np.pi - 1e-8, np.pi]:
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        R_k = rpy_to_rotation(rng.uniform(-2, 2, 3))
        R.append(R_k)
        R_d.append(axis_angle_rotation(axis, angle) @ R_k)
    R_d.append(np.full((3, 3), np.nan))
    R.append(np.eye(3))
    return np.array(R_d), np.array(R)


def test_batched_rotation_errors_are_bit_identical_to_the_single_one():
    R_d, R = _rotation_pairs()
    batch = rotation_errors(R_d, R)
    single = np.array([rotation_error(a, b) for a, b in zip(R_d, R)])
    assert batch.shape == (len(R), 3)
    assert np.array_equal(batch, single, equal_nan=True)
    assert rotation_errors(np.zeros((0, 3, 3)), np.zeros((0, 3, 3))).shape == (0, 3)


def test_batched_rpy_rotations_are_bit_identical():
    rpy = np.random.default_rng(2).uniform(-3, 3, (20, 3))
    assert np.array_equal(rpy_to_rotations(rpy), np.array([rpy_to_rotation(a) for a in rpy]))
    assert rpy_to_rotations(np.zeros((0, 3))).shape == (0, 3, 3)


@pytest.mark.parametrize(
    "orientation",
    [True, (np.array([3, 4]), np.array([0, 2])), (np.array([], dtype=int), np.array([], dtype=int))],
)
def test_batched_tracking_errors_are_each_rows_error(orientation):
    rng = np.random.default_rng(4)
    N, r = 15, 6 if orientation is True else 5
    x, x_d = rng.uniform(-1, 1, (N, r)), rng.uniform(-1, 1, (N, r))
    R = np.array([rpy_to_rotation(a) for a in rng.uniform(-2, 2, (N, 3))])
    batch = tracking_errors(x, R, x_d, orientation)
    single = np.array([tracking_error(x[k], R[k], x_d[k], orientation) for k in range(N)])
    assert np.array_equal(batch, single)
