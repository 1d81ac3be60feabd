"""The estimated workspace: the static (wrench-feasible) workspace's seeded bounding box of the
operational point, infinite limits replaced, and the axes the point can move along at a pose."""

import numpy as np
import yaml

import drake_cable as dc
from drake_cable.errors import CableGeometryError
from drake_cable.model import statics as statics_module
from drake_cable.model.loader import parse_spec
from drake_cable.model.model_library import resolve_model_path
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.model.workspace import (
    OPEN_REVOLUTE_RANGE,
    estimate_workspace,
    is_statically_held,
    movable_axes,
    sample_poses,
    sampling_limits,
)
from tests.model_cases import straight_arm


def test_the_poses_are_the_start_the_seeded_draws_and_the_points_on_the_segments_to_them(robots):
    robot = robots["bmarm"]
    poses = sample_poses(robot, samples=5, seed=3, steps=4)
    assert len(poses) == 1 + 5 * 4
    q0 = robot.q_initial
    np.testing.assert_array_equal(poses[0], q0)
    low, high = sampling_limits(robot)
    rng = np.random.default_rng(3)
    for i in range(5):
        draw = rng.uniform(low, high)
        segment = poses[1 + 4 * i : 1 + 4 * (i + 1)]
        np.testing.assert_allclose(segment[-1], draw, rtol=0, atol=1e-15)
        np.testing.assert_allclose(segment[1], q0 + 0.5 * (draw - q0), rtol=0, atol=1e-15)


def test_the_box_is_over_the_held_poses_only_and_is_seeded(robots):
    robot = robots["bmarm"]
    ws = estimate_workspace(robot, samples=50, seed=3)
    poses = sample_poses(robot, samples=50, seed=3)
    held = [q for q in poses if minimum_norm_actuation(robot, q) is not None]
    assert ws.tried == len(poses) == 1 + 50 * 8 and ws.held == len(held)
    assert 0 < ws.held < ws.tried  # BMArm cannot hold every pose within its joint limits
    points = np.array([robot.operational_point(q) for q in held])
    np.testing.assert_array_equal(ws.lower, points.min(axis=0))
    np.testing.assert_array_equal(ws.upper, points.max(axis=0))
    x0 = robot.operational_point(robot.q_initial)  # the start is held: it is in the box
    assert np.all(ws.lower <= x0) and np.all(x0 <= ws.upper)
    # smaller than the kinematic box of the same poses on some side
    everywhere = np.array([robot.operational_point(q) for q in poses])
    assert np.all(everywhere.min(axis=0) <= ws.lower) and np.all(ws.upper <= everywhere.max(axis=0))
    assert np.any(ws.extent < everywhere.max(axis=0) - everywhere.min(axis=0) - 1e-3)
    again = estimate_workspace(robot, samples=50, seed=3)
    assert np.array_equal(again.lower, ws.lower) and np.array_equal(again.upper, ws.upper)
    assert ws.size == ws.extent.max() and np.allclose(ws.centre, (ws.lower + ws.upper) / 2)
    # BMArm's links are 0.6 m long in all: the box is of that order
    assert 0.3 < ws.size < 1.3


def test_a_robot_that_holds_no_pose_has_a_box_of_its_start_point(tmp_path):
    data = yaml.safe_load(resolve_model_path("bmarm").read_text())
    for cable in data["cables"]:
        cable["f_min"], cable["f_max"] = 0.0, 1.0
    (tmp_path / "weak.yaml").write_text(yaml.safe_dump(data))
    robot = dc.load_robot(tmp_path / "weak.yaml")
    assert not is_statically_held(robot, robot.q_initial)
    ws = estimate_workspace(robot, samples=10)
    assert ws.held == 0 and ws.tried == 81 and ws.size == 0.0
    np.testing.assert_array_equal(ws.lower, robot.operational_point(robot.q_initial))


def test_an_undefined_cable_geometry_counts_as_not_held(robots, monkeypatch):
    robot = robots["bmarm"]
    assert is_statically_held(robot, robot.q_initial)

    def undefined(robot, q):
        raise CableGeometryError("bmarm: cables[0]: undefined")

    monkeypatch.setattr(statics_module, "minimum_norm_actuation", undefined)
    assert not is_statically_held(robot, robot.q_initial)


def test_infinite_limits_are_replaced_around_q_initial():
    model = straight_arm()  # universal joints without limits, motor-driven without bounds
    robot = dc.load_robot(parse_spec(model))
    assert np.all(np.isinf(robot.q_min))
    low, high = sampling_limits(robot)
    np.testing.assert_allclose(low, robot.q_initial - OPEN_REVOLUTE_RANGE)
    np.testing.assert_allclose(high, robot.q_initial + OPEN_REVOLUTE_RANGE)
    ws = estimate_workspace(robot, samples=300)
    assert ws.held == ws.tried  # its motors hold every pose
    assert 0.6 < ws.size <= 0.8 + 1e-9  # a 0.4 m arm turning everywhere: a box up to 0.8 m wide


def test_movable_axes():
    robot = dc.load_robot(parse_spec(straight_arm()))
    np.testing.assert_array_equal(movable_axes(robot, robot.q_initial), [1, 2])  # straight along x
    bent = robot.q_initial + np.array([0.0, 0.6, 0.0, 0.4])
    np.testing.assert_array_equal(movable_axes(robot, bent), [0, 1, 2])
