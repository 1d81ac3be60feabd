"""Headless runs: a set-point is reached, runs are deterministic, failures are recorded,
outputs are written."""

import json

import numpy as np
import pytest

from drake_cable.closed_loop import build_closed_loop
from drake_cable.control.diagnostics import TIMING_FIELDS, ControllerDiagnostics
from drake_cable.run_loop import simulate
from drake_cable.runner import run_scenario
from drake_cable.scenario import load_scenario, parse_scenario

SET_POINT = """
name: set_point
robot: bmarm
trajectory: {shape: waypoints, points: [[0.01, 0.0, 0.01]], segment_durations: [1.0], duration: 1.0}
duration: 3.0
controller: {rate_hz: 100, kp: [200], kd: [28]}
theta: {alpha: 1.0e-6, beta: 0.0}
"""


def test_static_set_point_is_reached():
    result = run_scenario(parse_scenario(SET_POINT, "set_point.yaml"))
    assert result.success, result.summary["failure_reason"]
    tr = result.trace
    target = tr["x_d"][-1]
    np.testing.assert_allclose(target - tr["x_d"][0], [0.01, 0.0, 0.01], atol=1e-12)
    assert np.linalg.norm(tr["x"][-1] - target) < 1e-4
    assert np.abs(tr["v"][-1]).max() < 1e-3
    assert np.linalg.norm(tr["x"][0] - tr["x_d"][0]) < 1e-12  # the run starts with zero error


def comparable(trace):
    keep = [i for i, n in enumerate(trace["diagnostics_names"]) if n not in TIMING_FIELDS]
    return {
        k: (v[:, keep] if k == "diagnostics" else v) for k, v in trace.items() if k != "diagnostics_names"
    }


def test_same_scenario_twice_gives_identical_traces():
    s = load_scenario("spiderarm_rose")
    s.duration = 1.0
    a = run_scenario(s).trace
    b = run_scenario(s).trace
    built = build_closed_loop(s)
    c = simulate(built).trace
    d = simulate(built).trace  # a reset diagram reproduces the run exactly
    for other in (b, c, d):
        for key, value in comparable(a).items():
            np.testing.assert_array_equal(value, comparable(other)[key], err_msg=key)


def test_tracking_error_bound_ends_the_run_as_a_failure():
    s = parse_scenario(SET_POINT, "set_point.yaml")
    s.simulation.max_tracking_error = 1e-5
    result = run_scenario(s)
    assert not result.success
    assert "tracking error" in result.summary["failure_reason"]
    assert 0 < result.summary["failure_time"] < 1.0
    assert len(result.trace["t"]) == round(result.summary["failure_time"] / 0.01) + 1


def test_infeasible_controller_ends_the_run_as_a_failure():
    built = build_closed_loop(parse_scenario(SET_POINT, "set_point.yaml"))
    built.controller.law.a_max = built.controller.law.a_min - 1.0  # contradictory bounds
    result = simulate(built)
    assert not result.success
    assert result.summary["failure_time"] == 0.0
    assert "infeasible" in result.summary["failure_reason"]
    assert ControllerDiagnostics(result.trace["diagnostics"][-1]).status == 1


def test_outputs_are_written(tmp_path):
    s = load_scenario("bmarm_star")
    s.duration = 0.5
    result = run_scenario(s, out_dir=tmp_path / "run")
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    for key in (
        "success",
        "failure_time",
        "failure_reason",
        "rmse",
        "max_tracking_error",
        "mean_cable_force_norm",
        "mean_direct_actuation_norm",
        "controller_time_ms",
        "wall_time_s",
        "min_manipulability",
        "min_cable_link_distance",
    ):
        assert key in summary, key
    assert set(summary["rmse"]) == {"x", "y", "z"}
    assert summary["mean_direct_actuation_norm"] is None and summary["min_cable_link_distance"] is None
    assert set(summary["controller_time_ms"]) == {"mean", "p50", "p99", "max"}
    trace = np.load(tmp_path / "run" / "trace.npz")
    for key in ("t", "x_d", "x", "q", "v", "a", "diagnostics"):
        assert trace[key].shape[0] == 50, key
    for plot in ("tracking.png", "joints.png", "actuation.png", "manipulability.png"):
        assert (tmp_path / "run" / plot).stat().st_size > 1000
    assert result.summary["ticks"] == 50


@pytest.mark.parametrize("name", ["spiderarm_rose"])
def test_pose_summary_has_orientation_axes(name):
    s = load_scenario(name)
    s.duration = 0.3
    summary = run_scenario(s).summary
    assert set(summary["rmse"]) == {"x", "y", "z", "rot_x", "rot_y", "rot_z"}
    assert summary["min_cable_link_distance"] > 0.1 and summary["mean_direct_actuation_norm"] > 0


def test_cli_run_applies_overrides_and_records_them(tmp_path, capsys):
    import json

    from drake_cable.cli import main

    rc = main(["run", "bmarm_star", "--duration", "0.2", "--no-progress", "--out", str(tmp_path)]
              + ["--set", "theta.beta=0.01", "--set", "controller.avoidance_form=caspr"])  # fmt: skip
    assert rc == 0
    settings = json.loads((tmp_path / "summary.json").read_text())["settings"]
    assert settings["theta"]["beta"] == 0.01 and settings["controller"]["avoidance_form"] == "caspr"
    assert main(["run", "bmarm_star", "--set", "theta.alpha=-1", "--out", str(tmp_path / "bad")]) == 2
    assert "theta.alpha" in capsys.readouterr().err
