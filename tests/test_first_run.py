"""`drake-cable try MODEL`: a first run end to end (outputs, the scenario file that reproduces
it), the trajectory plan (size, axes, static dry run), the generic settings, robots without
cables, bad arguments."""

import json

import numpy as np
import pytest
import yaml

import drake_cable as dc
from drake_cable.cli import main
from drake_cable.errors import DrakeCableError
from drake_cable.first_paths import static_dry_run
from drake_cable.first_run import (
    GENERIC_CONTROLLER,
    WORKSPACE_SHARE,
    generic_controller,
    plan_trajectory,
    write_first_scenario,
)
from drake_cable.model.loader import parse_spec
from drake_cable.model.workspace import estimate_workspace
from drake_cable.output_set import set_problems
from tests.model_cases import straight_arm


def test_try_runs_a_small_model_end_to_end_and_its_scenario_reproduces_it(tmp_path):
    out = tmp_path / "try"
    rc = main(["try", "bmarm", "--duration", "1.5", "--out", str(out), "--no-progress"])
    assert rc == 0
    for name in ("scenario.yaml", "summary.json", "trace.npz", "tracking.png", "animation.html"):
        assert (out / name).is_file(), name
    assert set_problems(out, "run") == []  # the scenario file is part of the run's set
    summary = json.loads((out / "summary.json").read_text())
    first = summary["first_run"]
    assert summary["success"] is True and summary["ticks"] == 150
    assert first["tracking_goal"] == pytest.approx(0.1 * first["trajectory_size"])
    assert summary["max_tracking_error"] <= first["tracking_goal"]
    settings = summary["settings"]["controller"]
    assert settings["null_space"]["weight"] == GENERIC_CONTROLLER["null_space"]["weight"] > 0
    assert (
        settings["rate_hz"] == 100 and settings["kp"] == [200] and summary["settings"]["theta"]["beta"] == 0
    )
    # the written scenario file is editable YAML that `run` takes and that gives the same trace
    text = (out / "scenario.yaml").read_text()
    assert text.startswith("# A first run of bmarm") and "drake-cable run THIS_FILE" in text
    again = tmp_path / "again"
    assert (
        main(["run", str(out / "scenario.yaml"), "--out", str(again), "--no-animation", "--no-progress"]) == 0
    )
    a, b = np.load(out / "trace.npz"), np.load(again / "trace.npz")
    for key in ("t", "x_d", "q", "v", "a"):
        assert np.array_equal(a[key], b[key]), key


def test_the_plan_is_sized_from_the_workspace_and_held_statically(robots):
    robot = robots["bmarm"]
    plan = plan_trajectory(robot, "helix", 10.0)
    ws = estimate_workspace(robot)
    assert plan.size == pytest.approx(WORKSPACE_SHARE * ws.size, rel=1e-5)
    assert (
        plan.notes[0].startswith("workspace (static, wrench-feasible")
        and f"{ws.held} of {ws.tried}" in plan.notes[0]
    )
    assert plan.section["radius"] == pytest.approx(plan.size / 2, rel=1e-5)
    # BMArm cannot hold a 5.5 cm helix from its start (its tensions would pass 80 N): a circle it can
    assert plan.section["shape"] == "circle" and "no helix is, so a circle instead" in plan.notes[-1]
    assert static_dry_run(robot, plan.section, plan.size) is None
    helix = {**plan.section, "shape": "spherical_helix", "height": plan.size, "turns": 2, "plane": "zy"}
    assert static_dry_run(robot, helix, plan.size) is not None
    circle = plan_trajectory(robot, "circle", 4.0)
    assert circle.section["shape"] == "circle" and circle.section["duration"] == 4.0
    with pytest.raises(DrakeCableError, match="--trajectory: expected one of helix, circle"):
        plan_trajectory(robot, "star")


def test_a_helix_where_the_cables_hold_one(robots):
    robot = robots["fastkit_planar"]
    plan = plan_trajectory(robot, "helix", 10.0)
    assert plan.section["shape"] == "spherical_helix" and plan.axes == ["x", "y", "z"]
    assert static_dry_run(robot, plan.section, plan.size) is None


def test_a_singular_start_leaves_the_lost_axis_alone(tmp_path):
    robot = dc.load_robot(parse_spec(straight_arm()))
    plan = plan_trajectory(robot, "helix", 10.0)
    assert plan.axes == ["y", "z"]
    assert plan.section["shape"] == "circle" and set(plan.section["plane"]) == {"y", "z"}
    assert any("cannot move along x at q_initial" in note for note in plan.notes)
    assert generic_controller(robot)["manipulability"] == {"enabled": False}  # no cables
    # and this robot without cables runs its first run
    (tmp_path / "arm.yaml").write_text(yaml.safe_dump(straight_arm()))
    rc = main(
        [
            "try",
            str(tmp_path / "arm.yaml"),
            "--duration",
            "1",
            "--out",
            str(tmp_path / "out"),
            "--no-animation",
        ]
    )
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert rc == 0 and summary["success"], summary["failure_reason"]
    assert yaml.safe_load((tmp_path / "out" / "scenario.yaml").read_text())["robot"] == str(
        tmp_path / "arm.yaml"
    )


def test_an_infeasible_start_is_named_by_try(tmp_path):
    from drake_cable.model.model_library import resolve_model_path

    data = yaml.safe_load(resolve_model_path("bmarm").read_text())
    for cable in data["cables"]:
        cable["f_min"], cable["f_max"] = 0.0, 1.0
    (tmp_path / "weak.yaml").write_text(yaml.safe_dump(data))
    rc = main(
        [
            "try",
            str(tmp_path / "weak.yaml"),
            "--duration",
            "1",
            "--out",
            str(tmp_path / "out"),
            "--no-animation",
        ]
    )
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert rc == 1 and summary["success"] is False and summary["ticks"] == 0
    assert summary["failure_reason"].startswith("infeasible start pose")
    text = (tmp_path / "out" / "scenario.yaml").read_text()
    # no pose tried is held by its weak cables: its static workspace is empty, the trajectory holds
    assert "no pose tried other than the start is held by tensions within bounds" in text
    assert yaml.safe_load(text)["trajectory"]["shape"] == "hold"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--duration", "0"], "--duration: must be a positive number"),
        (["--rate", "-5"], "--rate: must be a control rate"),
    ],
)
def test_bad_arguments_are_named(tmp_path, capsys, args, message):
    assert main(["try", "bmarm", "--out", str(tmp_path), *args]) == 2
    assert message in capsys.readouterr().err


def test_a_fast_passive_mode_is_reported_with_the_rate_that_holds_it(tmp_path):
    from drake_cable.first_run import fast_mode_note

    robot = dc.load_robot("bmarm")
    assert fast_mode_note(robot, 100.0) is None  # BMArm's start is slow to run away
    note = fast_mode_note(robot, 0.5)  # at 0.5 Hz every mode is fast
    assert note is not None and "--rate" in note
    path, _, _ = write_first_scenario("bmarm", tmp_path, "circle", 2.0, 0.5)
    assert "may diverge" in path.read_text()


def test_an_orientation_only_space_turns_its_body(tmp_path):
    from tests.model_cases import OPERATIONAL_SPACES, two_body_model

    model = two_body_model("spatial_xyz", operational_space=OPERATIONAL_SPACES["orientation"])
    for body in model["bodies"]:
        body["joint"]["actuated"] = True
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(model))
    robot = dc.load_robot(tmp_path / "m.yaml")
    plan = plan_trajectory(robot, "helix", 2.0)
    assert plan.section["shape"] == "hold" and plan.section["orientation"]["amplitude"] == pytest.approx(
        WORKSPACE_SHARE * np.pi
    )
    assert (
        main(
            [
                "try",
                str(tmp_path / "m.yaml"),
                "--duration",
                "2",
                "--out",
                str(tmp_path / "o"),
                "--no-animation",
            ]
        )
        == 0
    )
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["max_tracking_error"] is None
    assert summary["max_orientation_error"] < 0.1 * plan.size
    x_d = np.load(tmp_path / "o" / "trace.npz")["x_d"]
    assert np.abs(x_d - x_d[0]).max() > 0.05  # it turns


def test_held_modes_and_the_slowest_path_where_a_mode_is_fast_per_tick():
    robot = dc.load_robot("bmarm")  # its start's fastest held mode: ω ≈ 39/s
    assert "held_modes" not in generic_controller(robot, 100.0)["null_space"]  # ωT_s ≈ 0.4
    assert generic_controller(robot, 20.0)["null_space"]["held_modes"] is True  # ωT_s ≈ 2
    quick = plan_trajectory(robot, "helix", 10.0, 100.0)
    assert "faster than" not in quick.notes[-1]
    slow = plan_trajectory(robot, "helix", 10.0, 0.5)  # at 0.5 Hz every held path is fast
    assert "this one's fastest is the slowest" in slow.notes[-1]


@pytest.mark.slow
def test_a_start_whose_posture_cannot_be_kept_gets_a_planned_held_path(tmp_path):
    """CASPR's test_MCDM (9 joints, 20 cables): every trajectory keeping the start's posture
    leaves what the cables hold (or the reach of the nearly straight chain); `try` then plans
    the self-motion, and the run follows it within the goal."""
    from drake_cable.model.caspr.folder_import import import_caspr_folder
    from tests.caspr_fixtures import caspr_reference

    model = tmp_path / "mcdm.yaml"
    import_caspr_folder(caspr_reference() / "library" / "test_models" / "MCDM", model)
    robot = dc.load_robot(str(model))
    plan = plan_trajectory(robot, "helix", 10.0)
    assert plan.posture_path is not None and plan.section["shape"] == "spherical_helix"
    assert "plane_vectors" in plan.section  # the helix rising towards the workspace's centre
    assert static_dry_run(robot, plan.section, plan.size) is not None  # not held with the start's posture
    assert any("planned joint path" in note for note in plan.notes)
    rows = np.array(plan.posture_path)
    assert rows.shape == (41, robot.n + 1) and np.allclose(rows[0, 1:], robot.q_initial)
    out = tmp_path / "try"
    assert main(["try", str(model), "--out", str(out), "--no-progress", "--no-animation"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["max_tracking_error"] <= summary["first_run"]["tracking_goal"]
    written = yaml.safe_load((out / "scenario.yaml").read_text())
    assert np.array_equal(np.array(written["controller"]["null_space"]["posture_path"]), rows)
