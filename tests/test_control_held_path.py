"""The held joint path: the static tension margin (LP) against the static check, and a planned
path whose every pose reaches its sample and is held, within its step; where it stops, why."""

import numpy as np
import pytest

from drake_cable.control.held_path import MARGIN_CAP, plan_held_path, tension_margin
from drake_cable.model import statics
from drake_cable.model.loader import parse_spec
from drake_cable.model.robot import load_robot
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.trajectories import CylinderSineWave, PathTrajectory
from tests.model_cases import straight_arm


def test_the_margin_is_positive_exactly_where_tensions_within_bounds_hold_the_pose(robots):
    robot = robots["bmarm"]
    rng = np.random.default_rng(3)
    signs = set()
    for _ in range(12):
        q = robot.q_initial + rng.uniform(-0.6, 0.6, robot.n)
        margin = tension_margin(robot, q)
        held = minimum_norm_actuation(robot, q) is not None
        assert (margin >= -1e-9) == held, (q, margin)
        signs.add(held)
    assert signs == {True, False}  # both kinds of pose were tried


def test_the_margin_is_the_distance_of_the_best_holding_actuation_from_its_bounds(robots):
    robot = robots["bmarm"]
    q = robot.q_initial
    t = tension_margin(robot, q)
    a_min, a_max = robot.actuation_bounds()
    assert 0.0 < t < MARGIN_CAP

    # bounds moved inwards by just under t still hold q; by just over t they do not
    def holds(shift):
        lo, hi = a_min + shift, a_max - shift
        original = robot.actuation_bounds
        robot.actuation_bounds = lambda: (lo, hi)
        try:
            return statics.minimum_norm_actuation(robot, q) is not None
        finally:
            robot.actuation_bounds = original

    assert holds(0.99 * t) and not holds(1.01 * t + 1e-6)


def test_a_robot_without_bounds_has_the_capped_margin():
    robot = load_robot(parse_spec(straight_arm()))  # motors with unbounded efforts, no cables
    assert tension_margin(robot, robot.q_initial) == MARGIN_CAP


def _circle(robot, radius, plane="xz", duration=4.0):
    return PathTrajectory(
        CylinderSineWave(radius=radius, height=0.0, waves=1, plane=plane),
        robot.operational_point(robot.q_initial),
        duration,
    )


def test_a_planned_path_reaches_and_holds_every_sample_within_its_step(robots):
    robot = robots["bmarm"]
    trajectory = _circle(robot, 0.01)
    tolerance = 1e-5
    path = plan_held_path(robot, trajectory, tolerance, samples=12, step=0.1)
    assert path.stop is None and path.reason == ""
    assert len(path.times) == 13 and path.times[0] == 0.0 and path.times[-1] == pytest.approx(4.0)
    np.testing.assert_array_equal(path.postures[0], robot.q_initial)
    for t, q, margin in zip(path.times, path.postures, path.margins):
        x_d = trajectory.evaluate(t)[0]
        assert np.linalg.norm(robot.operational_point(q) - x_d) <= tolerance
        assert minimum_norm_actuation(robot, q) is not None and margin > 0.0
    assert np.all(np.linalg.norm(np.diff(path.postures, axis=0), axis=1) <= 0.1 * (1 + 1e-6))
    # as many-digit rows for the scenario file
    rows = path.rows()
    assert len(rows) == 13 and len(rows[0]) == robot.n + 1 and rows[3][0] == pytest.approx(1.0)


def test_a_path_out_of_reach_stops_and_says_why(robots):
    robot = robots["bmarm"]
    trajectory = _circle(robot, 2.0)  # metres: far beyond the arm
    path = plan_held_path(robot, trajectory, 1e-5, samples=8)
    assert path.stop is not None and 0.0 < path.stop <= 4.0
    assert "not reached" in path.reason or "within the step" in path.reason
    assert len(path.times) == len(path.postures) == len(path.margins) >= 1


def test_where_a_cables_geometry_is_undefined_the_path_stops_and_the_dry_run_too():
    from drake_cable.errors import CableGeometryError
    from drake_cable.first_paths import dry_run_path

    robot = load_robot("bmarm")  # its own instance: its actuation matrix is replaced below
    q0 = robot.q_initial.copy()
    original = robot.actuation_matrix

    def undefined_away_from_the_start(q):
        if np.linalg.norm(np.asarray(q) - q0) > 0.02:
            raise CableGeometryError("bmarm: cable_1: its attachments coincide (test)")
        return original(q)

    robot.actuation_matrix = undefined_away_from_the_start
    assert tension_margin(robot, q0 + 0.1) == -np.inf
    path = plan_held_path(robot, _circle(robot, 0.05), 1e-5, samples=8)
    assert path.stop is not None and ("cable_1" in path.reason or "held by tensions" in path.reason), (
        path.reason
    )
    section = {"shape": "circle", "duration": 4.0, "radius": 0.05, "plane": "xz"}
    stop, held = dry_run_path(robot, section, 0.1, samples=8)
    assert stop is not None and 0.0 < stop <= 4.0  # a stop, not the error
