"""The reference trajectory of every operational-space type starts at x0 = s2(q0), and a short
closed-loop run of each type tracks it (runner, metrics and plots follow the layout)."""

import numpy as np
import pytest
import yaml

import drake_cable as dc
from drake_cable.config.trajectory import OrientationConfig, TrajectoryConfig
from drake_cable.model.loader import parse_spec
from drake_cable.runner import run_scenario
from drake_cable.scenario import load_scenario
from drake_cable.trajectories import make_trajectory
from tests.model_cases import OPERATIONAL_SPACES, two_body_model


def hybrid_model(space: str) -> dict:
    model = two_body_model("spatial_xyz", operational_space=OPERATIONAL_SPACES[space])
    for body in model["bodies"]:
        body["joint"]["actuated"] = True
    return model


@pytest.mark.parametrize("space", sorted(OPERATIONAL_SPACES))
def test_reference_starts_at_x0_with_the_space_dimension(space):
    robot = dc.load_robot(parse_spec(hybrid_model(space)))
    q0 = robot.q_initial + 0.1
    config = TrajectoryConfig(
        shape="rose", duration=2.0, orientation=OrientationConfig(axis=[0, 1, 1], amplitude=0.2)
    )
    traj = make_trajectory(config, robot, q0)
    assert traj.dimension == robot.r
    x0, xd0, _ = traj.evaluate(0.0)
    np.testing.assert_allclose(x0, robot.operational_coordinates(q0), atol=1e-12)
    np.testing.assert_array_equal(xd0, 0.0)
    x1 = traj.evaluate(0.6)[0]
    assert np.abs(x1 - x0).max() > 1e-3  # it moves


@pytest.mark.parametrize("space", ["orientation", "points", "pose_subset"])
def test_a_short_run_of_each_new_space_tracks_its_reference(tmp_path, space):
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(hybrid_model(space)))
    (tmp_path / "scenario.yaml").write_text(
        """
name: new_space
robot: robot.yaml
trajectory: {shape: rose, amplitude: 0.05, duration: 2.0, orientation: {axis: [0, 0, 1], amplitude: 0.1}}
duration: 2.0
controller: {rate_hz: 100, kp: [400], kd: [40], manipulability: {enabled: false}}
theta: {alpha: 1.0e-9, beta: 0.0}
"""
    )
    scenario = load_scenario(tmp_path / "scenario.yaml")
    result = run_scenario(scenario, out_dir=tmp_path / "out")
    assert result.success, result.summary["failure_reason"]
    robot = dc.load_robot(tmp_path / "robot.yaml")
    assert set(result.summary["rmse"]) == set(robot.operational_space.error_labels)
    motion = np.abs(result.trace["x_d"] - result.trace["x_d"][0]).max(axis=0)
    rmse = np.array([result.summary["rmse"][k] for k in robot.operational_space.error_labels])
    assert motion.max() > 0.03 and np.all(rmse < 0.05 * motion.max()), (rmse, motion)
    assert (tmp_path / "out" / "tracking.png").exists()


def _weak_bmarm(tmp_path, f_max: float):
    """BMArm with every cable's f_max set: at 1 N no tensions hold its start pose."""
    from drake_cable.model.model_library import resolve_model_path

    data = yaml.safe_load(resolve_model_path("bmarm").read_text())
    for cable in data["cables"]:
        cable["f_min"] = 0.0
        cable["f_max"] = f_max
    (tmp_path / "weak.yaml").write_text(yaml.safe_dump(data))
    (tmp_path / "scenario.yaml").write_text(
        "name: weak\nrobot: weak.yaml\ntrajectory: {shape: star, duration: 5.0, plane: xz}\n"
        "controller: {rate_hz: 100, kp: [200], kd: [28]}\n"
    )
    return load_scenario(tmp_path / "scenario.yaml")


def test_a_start_pose_without_feasible_tensions_is_a_named_failure_before_simulating(tmp_path):
    from drake_cable.closed_loop import INFEASIBLE_START, build_closed_loop

    scenario = _weak_bmarm(tmp_path, 1.0)
    built = build_closed_loop(scenario)
    assert built.preflight_failure.startswith(INFEASIBLE_START)
    result = run_scenario(scenario, out_dir=tmp_path / "out")
    s = result.summary
    assert s["success"] is False and s["failure_time"] == 0.0 and s["ticks"] == 0
    assert s["failure_reason"].startswith(
        "infeasible start pose: no actuation (6 cables within [f_min, f_max])"
    )
    assert "unbalanced" in s["failure_reason"]
    assert len(result.trace["t"]) == 0
    import json

    written = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert written["success"] is False and written["failure_reason"] == s["failure_reason"]
    # the same robot with its real bounds starts (the check is not a blanket refusal)
    assert build_closed_loop(_weak_bmarm(tmp_path, 80.0)).preflight_failure is None


def test_a_robot_whose_joints_are_all_motor_driven_runs_with_the_default_controller(tmp_path):
    """p = n (no cable-driven coordinate, as CASPR's PlanarSnakeArm) and also no cables at all:
    the default controller leaves the manipulability term out, says so, and tracks."""
    for name, cables in (("hybrid", None), ("motors_only", [])):
        model = hybrid_model("position")
        if cables is not None:
            model["cables"] = cables
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(model))
        (tmp_path / f"{name}_scenario.yaml").write_text(
            f"name: {name}\nrobot: {name}.yaml\n"
            "trajectory: {shape: circle, radius: 0.02, duration: 1.0, plane: xy}\n"
            "controller: {rate_hz: 100, kp: [200], kd: [28]}\n"
        )
        scenario = load_scenario(tmp_path / f"{name}_scenario.yaml")
        from drake_cable.closed_loop import build_closed_loop

        built = build_closed_loop(scenario)
        assert any("manipulability: left out" in note for note in built.controller.law.notes)
        result = run_scenario(scenario, out_dir=tmp_path / name)
        assert result.success, result.summary["failure_reason"]
        assert result.summary["max_tracking_error"] < 2e-3
        assert (tmp_path / name / "actuation.png").exists() and not (
            tmp_path / name / "plot_error.txt"
        ).exists()


def test_a_run_does_per_step_only_the_cable_forces_and_per_tick_the_rest(monkeypatch):
    """Per 1 ms RK2 step the only Python is the cable force system's output, twice (one per
    stage); the controller updates once per tick, the loggers sample at the ticks only, and the
    simulator does not publish at every step."""
    from pydrake.systems.analysis import ExtractSimulatorConfig

    from drake_cable.closed_loop import build_closed_loop
    from drake_cable.run_loop import simulate
    from drake_cable.systems.cable_actuation import CableActuation
    from drake_cable.systems.controller import ReactiveController

    calls = {"cables": 0, "ticks": 0}
    calc, update = CableActuation._calc_generalized, ReactiveController._update

    def counted_calc(self, context, output):
        calls["cables"] += 1
        calc(self, context, output)

    def counted_update(self, context, discrete_state):
        calls["ticks"] += 1
        update(self, context, discrete_state)

    monkeypatch.setattr(CableActuation, "_calc_generalized", counted_calc)
    monkeypatch.setattr(ReactiveController, "_update", counted_update)
    scenario = load_scenario("bmarm_star")
    scenario.duration = 0.1
    built = build_closed_loop(scenario)
    # (drake 1.58 removed the option together with per-step publishing itself)
    assert not getattr(ExtractSimulatorConfig(built.simulator), "publish_every_time_step", False)
    calls.update(cables=0, ticks=0)
    result = simulate(built)
    ticks = len(result.trace["t"])
    steps = round(ticks * built.period / scenario.simulation.simulator.max_step_size)
    assert (ticks, steps) == (10, 100)
    assert calls == {"cables": 2 * steps, "ticks": ticks}
    context = built.simulator.get_context()
    for name, logger in built.loggers.items():
        times = logger.FindLog(context).sample_times()
        np.testing.assert_allclose(
            times, built.period * np.arange(ticks + 1), rtol=0, atol=1e-12, err_msg=name
        )


def test_a_run_longer_than_the_sampled_reference_is_refused_by_name():
    """The reference is sampled for the scenario's duration when the diagram is built: a run
    made longer afterwards is an error that says so, never a silently held reference."""
    from drake_cable.closed_loop import build_closed_loop
    from drake_cable.run_loop import simulate

    scenario = load_scenario("bmarm_star")
    scenario.duration = 0.1
    built = build_closed_loop(scenario)
    assert built.reference_ticks == 10
    scenario.duration = 0.05  # shorter runs are fine
    assert len(simulate(built).trace["t"]) == 5
    scenario.duration = 0.2
    with pytest.raises(ValueError, match="sampled for 10.*build it again"):
        simulate(built)
