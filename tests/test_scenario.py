"""Scenario files: every shipped one loads; bad ones give one clear ScenarioError."""

from pathlib import Path

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.scenario import apply_overrides, load_scenario, parse_scenario, shipped_scenarios

SHIPPED = shipped_scenarios()


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_load_and_build(name):
    from drake_cable.closed_loop import build_closed_loop

    s = load_scenario(name)
    assert s.name == name
    built = build_closed_loop(s)
    assert built.trajectory.duration > 0
    np.testing.assert_allclose(
        built.trajectory.evaluate(0.0)[0][:3], built.robot.operational_point(built.q0), atol=1e-12
    )


def test_table_iii_scenarios_are_shipped():
    for name in (
        "bmarm_star",
        "bmarm_star_twisted",
        "bmarm_star_twisted_avoid",
        "spiderarm_rose",
        "fastkit_helix",
    ):
        assert name in SHIPPED


@pytest.mark.parametrize(
    "text, message",
    [
        ("robot: bmarm\ncontroler: {}\n", "controler"),
        ("robot: bmarm\nmode: flying\n", "mode: unknown mode 'flying'"),
        ("robot: bmarm\ntrajectory: {shape: spiral}\n", "trajectory.shape: unknown shape 'spiral'"),
        ("robot: bmarm\ntrajectory: {duration: -1}\n", "trajectory.duration: must be positive"),
        ("robot: bmarm\ncontroller: {rate_hz: 0}\n", "controller.rate_hz"),
        ("robot: bmarm\ntheta: {alpha: 0}\n", "theta.alpha"),
        ("robot: bmarm\nsimulation: {simulator: {max_step_size: 0.005}}\n", "5 ms steps diverge"),
        ("robot: bmarm\ncontroller: {solver: cplex}\n", "controller.solver: unknown solver"),
        (
            "robot: bmarm\ncontroller: {avoidance_form: matlab}\n",
            "controller.avoidance_form: unknown avoidance form",
        ),
        ("robot: bmarm\ncontroller: {rate_hz: fast}\n", "controller.rate_hz: expected a number, got 'fast'"),
        (
            "robot: bmarm\ntrajectory: {shape: circle, plane_vectors: [[1, 0, 0], [2, 0, 0]]}\n",
            "trajectory.plane_vectors: must be two non-zero, non-parallel vectors",
        ),
        (
            "robot: bmarm\ntrajectory: {shape: circle, plane_vectors: [[1, 0], [0, 1]]}\n",
            "trajectory.plane_vectors: must be two distinct letters",
        ),
        (
            "robot: bmarm\ntrajectory: {shape: circle, plane: xz, plane_vectors: [[1, 0, 0], [0, 1, 0]]}\n",
            "trajectory.plane_vectors: give plane or plane_vectors, not both",
        ),
        (
            "robot: bmarm\ncontroller: {null_space: {weight: 1, posture_path: [[0, 0, 0, 0, 0], [0, 1, 1, 1, 1]]}}\n",
            "controller.null_space.posture_path: row 1: times must increase strictly",
        ),
    ],
)
def test_bad_scenarios(text, message):
    with pytest.raises(dc.ScenarioError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_scenario(text, "bad.yaml")


def test_errors_found_at_build_time_name_the_field():
    from drake_cable.closed_loop import build_closed_loop

    with pytest.raises(dc.ScenarioError, match="q_initial: expected 4 finite values"):
        build_closed_loop(parse_scenario("robot: bmarm\nq_initial: [0, 0]\n", "bad.yaml"))
    with pytest.raises(dc.ScenarioError, match="controller.kp: expected 1 or 3 finite values"):
        build_closed_loop(parse_scenario("robot: bmarm\ncontroller: {kp: [1, 2]}\n", "bad.yaml"))
    with pytest.raises(
        dc.ScenarioError, match="bad: robot: 'bmarmm': no such model file and no bundled robot"
    ):
        build_closed_loop(parse_scenario("robot: bmarmm\n", "bad.yaml"))
    with pytest.raises(dc.ScenarioError, match="trajectory"):
        build_closed_loop(parse_scenario("robot: bmarm\ntrajectory: {shape: rectangular}\n", "bad.yaml"))


def test_missing_scenario_file_lists_the_shipped_ones():
    with pytest.raises(dc.ScenarioError, match="shipped scenarios: .*bmarm_star"):
        load_scenario("no_such_scenario")


def test_robot_paths_are_relative_to_the_scenario(tmp_path):
    model = Path(__file__).parent / "models" / "branching.yaml"
    (tmp_path / "robot.yaml").write_text(model.read_text())
    path = tmp_path / "s.yaml"
    path.write_text("robot: robot.yaml\ntrajectory: {shape: hold, duration: 0.5}\n")
    s = load_scenario(path)
    assert Path(s.robot_path()) == tmp_path / "robot.yaml"


def test_overrides_change_one_field_and_keep_the_rest():
    s = load_scenario("fastkit_helix")
    t = apply_overrides(s, ["controller.avoidance_form=caspr", "theta.beta=0.01", "controller.kp=[100]"])
    assert (t.controller.avoidance_form, t.theta.beta, t.controller.kp) == ("caspr", 0.01, [100.0])
    assert t.controller.interference.body_pairs == s.controller.interference.body_pairs
    assert t.controller.rate_hz == s.controller.rate_hz and t.name == s.name
    assert s.controller.avoidance_form == "paper" and s.theta.beta == 0.1  # the original is kept


@pytest.mark.parametrize(
    "override, message",
    [
        ("theta.beta", "expected KEY=VALUE"),
        ("controler.kp=1", "override 'controler.kp=1': .*controler"),
        ("theta.beta=fast", "override 'theta.beta=fast'"),
        ("theta.alpha=-1", "theta.alpha"),
        ("controller.kp=[1", "not valid YAML at line 2"),
    ],
)
def test_bad_overrides_name_the_override(override, message):
    with pytest.raises(dc.ScenarioError, match=message):
        apply_overrides(load_scenario("bmarm_star"), [override])


def test_docs_list_every_setting_with_its_range():
    """docs/scenarios.md has a row for every field of a scenario file (a grouped row names the
    section's path once, then the other fields of the group)."""
    import typing

    from drake_cable.config.scenario import Scenario
    from drake_cable.files.typed import schema_fields

    lines = (Path(__file__).parents[1] / "docs" / "scenarios.md").read_text().splitlines()
    rows = [line for line in lines if line.startswith("| `")]

    def leaves(schema, prefix=""):
        for name, t in schema_fields(schema).items():
            inner = next((a for a in typing.get_args(t) if a is not type(None)), t)
            if schema_fields(inner) is not None and typing.get_origin(inner) is None:
                yield from leaves(inner, f"{prefix}{name}.")
            else:
                yield prefix, name

    missing = []
    for prefix, name in leaves(Scenario):
        first = [r.split("|")[1] for r in rows]
        if not any(
            f"`{prefix}{name}`" in cell or (prefix and f"`{prefix}" in cell and f"`{name}`" in cell)
            for cell in first
        ):
            missing.append(prefix + name)
    assert not missing, f"docs/scenarios.md lacks rows for {missing}"
