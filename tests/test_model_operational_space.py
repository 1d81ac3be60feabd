"""Every operational-space type: x, J, J̇q̇ from the compiled kinematics against Drake's plant
(CalcJacobian…, CalcBias…, body poses) to 1e-12 and against central finite differences (point
rows from x, orientation rows from R: world angular velocity)."""

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.model.loader import parse_spec
from drake_cable.rotations import rotation_to_rpy
from tests.model_cases import OPERATIONAL_SPACES, angular_velocity_fd, random_states, two_body_model

TOL = 1e-12


@pytest.fixture(scope="module")
def robots():
    return {
        name: dc.load_robot(parse_spec(two_body_model("spatial_xyz", operational_space=op), f"{name}.yaml"))
        for name, op in OPERATIONAL_SPACES.items()
    }


@pytest.mark.parametrize("name", sorted(OPERATIONAL_SPACES))
def test_compiled_operational_terms_match_the_plant(robots, name):
    robot = robots[name]
    for q, v in random_states(robot, seed=31):
        t = robot.tick_terms(q, v)
        x, R = robot.operational_frame(q)
        assert t.x.shape == (robot.r,) and t.J.shape == (robot.r, robot.n)
        np.testing.assert_allclose(t.x, x, atol=TOL, rtol=0)
        np.testing.assert_allclose(t.J, robot.operational_jacobian(q), atol=TOL, rtol=0)
        np.testing.assert_allclose(t.Jdot_v, robot.operational_bias(q, v), atol=TOL, rtol=0)
        space = robot.operational_space
        assert (R is None) == (not space.has_orientation) == (t.R is None)
        if space.has_orientation:
            np.testing.assert_allclose(t.R, R, atol=TOL)
            np.testing.assert_allclose(
                t.x[space.orientation_rows], rotation_to_rpy(R)[space.orientation_axes], atol=TOL
            )


@pytest.mark.parametrize("name", sorted(OPERATIONAL_SPACES))
def test_operational_jacobian_matches_central_differences(robots, name):
    robot = robots[name]
    space = robot.operational_space
    h = 1e-6
    for q, v in random_states(robot, seed=32, count=6):
        J = robot.operational_jacobian(q)
        rows = space.position_rows
        fd = np.column_stack(
            [
                (robot.operational_coordinates(q + h * e) - robot.operational_coordinates(q - h * e))[rows]
                / (2 * h)
                for e in np.eye(robot.n)
            ]
        )
        np.testing.assert_allclose(J[rows], fd, atol=1e-7)
        if space.has_orientation:
            omega = angular_velocity_fd(lambda qq: robot.operational_frame(qq)[1], q, h)
            np.testing.assert_allclose(J[space.orientation_rows], omega[space.orientation_axes], atol=1e-7)
        Jdot = (robot.operational_jacobian(q + h * v) - robot.operational_jacobian(q - h * v)) / (2 * h)
        np.testing.assert_allclose(robot.operational_bias(q, v), Jdot @ v, atol=1e-6)


def test_layouts_and_labels(robots):
    pose = robots["pose_subset"].operational_space
    assert pose.labels == ["y", "z", "roll", "yaw"] and pose.error_labels == ["y", "z", "rot_x", "rot_z"]
    np.testing.assert_array_equal(pose.orientation_rows, [2, 3])
    np.testing.assert_array_equal(pose.orientation_axes, [0, 2])
    assert not pose.is_pose and robots["pose"].operational_space.is_pose
    points = robots["points"].operational_space
    assert points.labels == [
        "points[0].x",
        "points[0].y",
        "points[0].z",
        "points[1].x",
        "points[1].y",
        "points[2].z",
    ]
    assert not points.has_orientation
    orientation = robots["orientation"].operational_space
    assert orientation.labels == ["roll", "pitch", "yaw"] and len(orientation.position_rows) == 0


def test_operational_points_are_the_points_in_world(robots):
    robot = robots["points"]
    q = robot.q_initial + 0.2
    starts = robot.operational_points(q)
    x = robot.operational_coordinates(q)
    np.testing.assert_allclose(starts[0], x[:3])
    np.testing.assert_allclose(starts[1][:2], x[3:5])
    np.testing.assert_allclose(starts[2][2], x[5])
    np.testing.assert_allclose(robot.operational_point(q), starts[0])


def _frames_row_by_row(robot, Q):
    frames = [robot.operational_frame(q) for q in Q]
    x = np.array([f[0] for f in frames])
    R = np.array([f[1] for f in frames]) if robot.operational_space.has_orientation else None
    return x, R


@pytest.mark.parametrize("name", sorted(OPERATIONAL_SPACES))
def test_operational_frames_are_each_rows_frame_bit_for_bit(robots, name):
    """The trace's batched frames (one Drake pose per row, stacked products) give exactly the
    values of ``operational_frame`` row by row."""
    robot = robots[name]
    Q = np.array([q for q, _ in random_states(robot, seed=7)])
    x, R = robot.operational_frames(Q)
    x_ref, R_ref = _frames_row_by_row(robot, Q)
    assert np.array_equal(x, x_ref)
    assert (R is None) == (R_ref is None)
    if R is not None:
        assert np.array_equal(R, R_ref) and R.flags["C_CONTIGUOUS"]
    # the private context's cache still answers single queries correctly afterwards
    np.testing.assert_array_equal(robot.operational_frame(Q[0])[0], x_ref[0])


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_operational_frames_of_the_bundled_robots(name):
    robot = dc.load_robot(name)
    rng = np.random.default_rng(3)
    Q = robot.q_initial + 0.2 * rng.standard_normal((12, robot.n))
    x, R = robot.operational_frames(Q)
    x_ref, R_ref = _frames_row_by_row(robot, Q)
    assert np.array_equal(x, x_ref)
    assert R is None if R_ref is None else np.array_equal(R, R_ref)
    empty_x, _ = robot.operational_frames(np.zeros((0, robot.n)))
    assert empty_x.shape == (0, robot.r)
    with pytest.raises(ValueError, match="q_rows must have shape"):
        robot.operational_frames(np.zeros(robot.n))
