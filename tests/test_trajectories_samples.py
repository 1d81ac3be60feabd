"""A user's own trajectory: way points (with angles) and a CSV of time and pose in the scenario
file; interpolation, angular velocity, start checks and every bad-file message."""

import numpy as np
import pytest
import yaml

import drake_cable as dc
from drake_cable.config.trajectory import TrajectoryConfig
from drake_cable.errors import ScenarioError, TrajectoryError
from drake_cable.model.loader import parse_spec
from drake_cable.rotations import rpy_to_rotation
from drake_cable.runner import run_scenario
from drake_cable.scenario import load_scenario, scenario_directory
from drake_cable.trajectories import make_trajectory
from drake_cable.trajectories.samples import (
    SampledOrientation,
    SplineTrajectory,
    angular_velocity_map,
    read_pose_csv,
)
from tests.model_cases import OPERATIONAL_SPACES, two_body_model


def _fd(f, t, h=1e-6):
    return (f(t + h) - f(t - h)) / (2 * h)


def test_the_spline_passes_through_the_samples_at_rest_at_both_ends():
    times = np.array([0.0, 0.5, 1.2, 2.0])
    values = np.array([[0, 0, 0], [0.1, 0.0, -0.02], [0.05, 0.03, 0.0], [0.0, 0.0, 0.01]])
    traj = SplineTrajectory(times, values)
    for t, v in zip(times, values):
        np.testing.assert_allclose(traj.evaluate(t)[0], v, atol=1e-12)
    assert np.array_equal(traj.evaluate(0.0)[1], np.zeros(3)) and np.array_equal(
        traj.evaluate(2.0)[1], np.zeros(3)
    )
    np.testing.assert_allclose(traj._evaluate(1e-9)[1], 0.0, atol=1e-6)  # clamped: zero end velocity
    for t in (0.3, 0.9, 1.7):  # derivatives are the position's
        x, xd, xdd = traj.evaluate(t)
        np.testing.assert_allclose(xd, _fd(lambda s: traj.evaluate(s)[0], t), atol=1e-6)
        np.testing.assert_allclose(xdd, _fd(lambda s: traj.evaluate(s)[1], t), atol=1e-5)
    # continuous second derivative across a sample
    np.testing.assert_allclose(traj.evaluate(0.5 - 1e-7)[2], traj.evaluate(0.5 + 1e-7)[2], atol=1e-4)


def test_angular_velocity_of_angle_rates_is_the_rotations():
    rpy = lambda t: np.array([0.3 * np.sin(t), -0.2 + 0.4 * t, 1.0 - 0.5 * t**2])  # noqa: E731
    t = 0.7
    R, Rd = rpy_to_rotation(rpy(t)), _fd(lambda s: rpy_to_rotation(rpy(s)), t)
    W = Rd @ R.T  # [ω]×
    omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
    E, _ = angular_velocity_map(rpy(t), _fd(rpy, t))
    np.testing.assert_allclose(E @ _fd(rpy, t), omega, atol=1e-7)
    # and the acceleration: ω̇ = E ρ̈ + Ė ρ̇
    angles = SplineTrajectory(np.linspace(0, 2, 9), np.array([rpy(s) for s in np.linspace(0, 2, 9)]))
    ref = SampledOrientation(angles)
    _, w, dw = ref.at(0.8, 2.0)
    np.testing.assert_allclose(dw, _fd(lambda s: ref.at(s, 2.0)[1], 0.8), atol=1e-6)
    R0 = rpy_to_rotation([0.1, 0.2, 0.3])
    shifted = SampledOrientation(angles, R0)
    np.testing.assert_allclose(shifted.at(0.8, 2.0)[0], ref.at(0.8, 2.0)[0] @ R0, atol=1e-14)
    np.testing.assert_allclose(shifted.at(0.8, 2.0)[1], w, atol=1e-14)  # R0 on the right: same ω_W


def _csv(tmp_path, text, name="path.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_csv_reader_takes_columns_in_any_order(tmp_path):
    path = _csv(tmp_path, "x,t,z,y\n0,0,0,0\n0.1,1.5,0.2,0.0\n")
    t, p, angles = read_pose_csv(path)
    np.testing.assert_array_equal(t, [0, 1.5])
    np.testing.assert_array_equal(p[1], [0.1, 0.0, 0.2])
    assert angles is None
    t, p, angles = read_pose_csv(
        _csv(tmp_path, "t,x,y,z,yaw,pitch,roll\n0,0,0,0,0,0,0\n1,0,0,0,0.3,0.2,0.1\n")
    )
    np.testing.assert_array_equal(angles[1], [0.1, 0.2, 0.3])


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "empty"),
        ("t,x,y\n0,0,0\n1,0,0\n", r"row 1: missing column\(s\) \['z'\]"),
        ("t,x,y,z,w\n0,0,0,0,0\n", "row 1: the header must name"),
        ("t,x,y,z,roll\n0,0,0,0,0\n1,0,0,0,0\n", "roll, pitch, yaw all or none"),
        ("t,x,y,z\n0,0,0,0\n", "needs at least 2 samples"),
        ("t,x,y,z\n0,0,0,0\n1,0,0\n", "row 3: expected 4 values, got 3"),
        ("t,x,y,z\n0,0,0,0\n1,0,a,0\n", "row 3: values must be numbers"),
        ("t,x,y,z\n0,0,0,0\n1,0,nan,0\n", "row 3: values must be finite"),
        ("t,x,y,z\n0.5,0,0,0\n1,0,0,0\n", "row 2: the first time must be 0"),
        ("t,x,y,z\n0,0,0,0\n1,0,0,0\n1,0,0,0\n", "row 4: times must increase strictly"),
    ],
)
def test_a_bad_csv_names_the_file_and_the_row(tmp_path, text, message):
    path = _csv(tmp_path, text)
    with pytest.raises(TrajectoryError, match=message) as info:
        read_pose_csv(path)
    assert str(path) in str(info.value)
    with pytest.raises(TrajectoryError, match="cannot read"):
        read_pose_csv(tmp_path / "missing.csv")


def _robot(space="position"):
    model = two_body_model("spatial_xyz", operational_space=OPERATIONAL_SPACES[space])
    for body in model["bodies"]:
        body["joint"]["actuated"] = True
    return dc.load_robot(parse_spec(model))


def test_csv_in_the_start_frame_and_in_the_world_frame(tmp_path):
    robot = _robot()
    q0 = robot.q_initial
    x0 = robot.operational_point(q0)
    _csv(tmp_path, "t,x,y,z\n0,0,0,0\n1,0.05,0,0\n2,0.05,0.05,0\n")
    offsets = make_trajectory(
        TrajectoryConfig(shape="csv", file="path.csv", duration=2.0), robot, q0, tmp_path
    )
    np.testing.assert_allclose(offsets.evaluate(1.0)[0], x0 + [0.05, 0, 0], atol=1e-12)
    rows = "\n".join(
        ",".join(f"{v:.12f}" for v in [t, *(x0 + d)]) for t, d in [(0, [0, 0, 0]), (1, [0.05, 0, 0])]
    )
    _csv(tmp_path, "t,x,y,z\n" + rows + "\n", "world.csv")
    world = make_trajectory(
        TrajectoryConfig(shape="csv", file=str(tmp_path / "world.csv"), frame="world", duration=1.0),
        robot,
        q0,
    )
    np.testing.assert_allclose(world.evaluate(1.0)[0], x0 + [0.05, 0, 0], atol=1e-9)
    np.testing.assert_allclose(world.evaluate(0.0)[0], x0, atol=1e-15)


def test_the_first_sample_must_be_where_the_robot_is(tmp_path):
    robot = _robot()
    _csv(tmp_path, "t,x,y,z\n0,0.01,0,0\n1,0.05,0,0\n")
    with pytest.raises(
        ScenarioError, match=r"row 2: the first position must be 0 \(offsets from the start\)"
    ):
        make_trajectory(
            TrajectoryConfig(shape="csv", file="path.csv", duration=1.0), robot, robot.q_initial, tmp_path
        )
    with pytest.raises(ScenarioError, match="the first position must be the start x0"):
        make_trajectory(
            TrajectoryConfig(shape="csv", file="path.csv", frame="world", duration=1.0),
            robot,
            robot.q_initial,
            tmp_path,
        )
    _csv(tmp_path, "t,x,y,z\n0,0,0,0\n1,0.05,0,0\n")
    with pytest.raises(
        ScenarioError, match=r"duration 5 s, but .*path.csv last 1 s: set trajectory.duration: 1"
    ):
        make_trajectory(TrajectoryConfig(shape="csv", file="path.csv"), robot, robot.q_initial, tmp_path)


def test_angles_follow_the_csv_on_a_pose_space_and_are_refused_without_one(tmp_path):
    robot = _robot("pose")
    q0 = robot.q_initial
    R0 = robot.tick_terms(q0, np.zeros(robot.n)).R
    _csv(tmp_path, "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n1,0.02,0,0,0,0,0.3\n2,0.02,0,0,0,0,0\n")
    traj = make_trajectory(TrajectoryConfig(shape="csv", file="path.csv", duration=2.0), robot, q0, tmp_path)
    x, xd, _ = traj.evaluate(1.0)
    from drake_cable.rotations import rotation_to_rpy

    np.testing.assert_allclose(x[3:], rotation_to_rpy(rpy_to_rotation([0, 0, 0.3]) @ R0), atol=1e-12)
    np.testing.assert_allclose(xd[3:], 0.0, atol=1e-12)  # the middle of a symmetric swing: at rest
    with pytest.raises(ScenarioError, match="has no orientation rows"):
        make_trajectory(TrajectoryConfig(shape="csv", file="path.csv", duration=2.0), _robot(), q0, tmp_path)
    _csv(tmp_path, "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0.2,0,0\n1,0.02,0,0,0,0,0.3\n", "tilted.csv")
    with pytest.raises(ScenarioError, match="the first roll, pitch, yaw must give the start orientation"):
        make_trajectory(TrajectoryConfig(shape="csv", file="tilted.csv", duration=1.0), robot, q0, tmp_path)


def test_way_points_with_angles(tmp_path):
    robot = _robot("pose")
    q0 = robot.q_initial
    R0 = robot.tick_terms(q0, np.zeros(robot.n)).R
    config = TrajectoryConfig(
        shape="waypoints",
        points=[[0.02, 0, 0, 0, 0, 0.2], [0.02, 0.02, 0, 0, 0, 0]],
        segment_durations=[1.0, 1.5],
        duration=2.5,
    )
    traj = make_trajectory(config, robot, q0)
    x, xd, xdd = traj.evaluate(1.0)  # at a way point: at rest, its pose
    x0 = robot.operational_point(q0)
    np.testing.assert_allclose(x[:3], x0 + [0.02, 0, 0], atol=1e-12)
    from drake_cable.rotations import rotation_error

    np.testing.assert_allclose(
        rotation_error(rpy_to_rotation(x[3:]), rpy_to_rotation([0, 0, 0.2]) @ R0), 0.0, atol=1e-12
    )
    np.testing.assert_allclose(xd, 0.0, atol=1e-12)
    _, xd_mid, _ = traj.evaluate(0.5)
    np.testing.assert_allclose(xd_mid[3:5], 0.0, atol=1e-12)
    assert xd_mid[5] > 0.0  # turning about world z towards yaw 0.2
    with pytest.raises(ScenarioError, match="way points last 2.5 s"):
        make_trajectory(TrajectoryConfig(**{**config.__dict__, "duration": 2.0}), robot, q0)


def test_config_checks_the_new_fields():
    assert TrajectoryConfig(shape="csv").problems()[0][0] == "file"
    assert [n for n, _ in TrajectoryConfig(frame="base").problems()] == ["frame"]
    bad = TrajectoryConfig(
        shape="waypoints", points=[[0, 0, 0, 0, 0, 0], [0, 0, 0]], segment_durations=[1, 1]
    )
    assert any(n == "points[1]" for n, _ in bad.problems())


def test_a_scenario_with_a_csv_runs_from_its_folder(tmp_path):
    """The shipped example (diagrams/bmarm_figure_eight.yaml) finds its CSV next to it and tracks."""
    scenario = load_scenario("bmarm_figure_eight")
    scenario.duration = 2.0
    result = run_scenario(scenario)
    assert result.success and result.summary["max_tracking_error"] < 2e-3
    moved = np.abs(result.trace["x_d"] - result.trace["x_d"][0]).max()
    assert moved > 0.02
    # the same trajectory from a copy of the file elsewhere: the path is relative to the scenario
    scenario_dir = scenario_directory()
    data = yaml.safe_load((scenario_dir / "bmarm_figure_eight.yaml").read_text())
    (tmp_path / "copy.csv").write_text((scenario_dir / "bmarm_figure_eight.csv").read_text())
    data["trajectory"]["file"] = "copy.csv"
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    copy = load_scenario(tmp_path / "s.yaml")
    copy.duration = 0.5
    assert run_scenario(copy).success
