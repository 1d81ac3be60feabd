"""The estimated workspace: a seeded bounding box of the operational point, infinite limits
replaced, and the axes the point can move along at a pose."""

import numpy as np

import drake_cable as dc
from drake_cable.model.loader import parse_spec
from drake_cable.model.workspace import (
    OPEN_REVOLUTE_RANGE,
    estimate_workspace,
    movable_axes,
    sampling_limits,
)
from tests.model_cases import straight_arm


def test_the_box_holds_the_start_and_every_sample_and_is_seeded(robots):
    robot = robots["bmarm"]
    ws = estimate_workspace(robot, samples=50, seed=3)
    x0 = robot.operational_point(robot.q_initial)
    assert np.all(ws.lower <= x0) and np.all(x0 <= ws.upper)
    low, high = sampling_limits(robot)
    rng = np.random.default_rng(3)
    points = np.array([robot.operational_point(rng.uniform(low, high)) for _ in range(50)] + [x0])
    np.testing.assert_array_equal(ws.lower, points.min(axis=0))
    np.testing.assert_array_equal(ws.upper, points.max(axis=0))
    again = estimate_workspace(robot, samples=50, seed=3)
    assert np.array_equal(again.lower, ws.lower) and np.array_equal(again.upper, ws.upper)
    assert ws.size == ws.extent.max() and np.allclose(ws.centre, (ws.lower + ws.upper) / 2)
    # BMArm's links are 0.6 m long in all: the box is of that order
    assert 0.3 < ws.size < 1.3


def test_infinite_limits_are_replaced_around_q_initial():
    model = straight_arm()  # universal joints without limits
    robot = dc.load_robot(parse_spec(model))
    assert np.all(np.isinf(robot.q_min))
    low, high = sampling_limits(robot)
    np.testing.assert_allclose(low, robot.q_initial - OPEN_REVOLUTE_RANGE)
    np.testing.assert_allclose(high, robot.q_initial + OPEN_REVOLUTE_RANGE)
    ws = estimate_workspace(robot, samples=300)
    assert 0.6 < ws.size <= 0.8 + 1e-9  # a 0.4 m arm turning everywhere: a box up to 0.8 m wide


def test_movable_axes():
    robot = dc.load_robot(parse_spec(straight_arm()))
    np.testing.assert_array_equal(movable_axes(robot, robot.q_initial), [1, 2])  # straight along x
    bent = robot.q_initial + np.array([0.0, 0.6, 0.0, 0.4])
    np.testing.assert_array_equal(movable_axes(robot, bent), [0, 1, 2])
