"""Cable geometry that is undefined only at some pose (a segment that collapses, a swivel
pulley's next point on its axis): the public model API names the cable, the compiled kernels
give NaN (never a ZeroDivisionError), the controller's tick and the run end with a named
failure, and a scenario that starts there is refused."""

import numpy as np
import pytest
import yaml

import drake_cable as dc
from drake_cable.closed_loop import build_closed_loop
from drake_cable.control.diagnostics import GEOMETRY, OK
from drake_cable.control.reactive import ReactiveLaw
from drake_cable.errors import CableGeometryError
from drake_cable.model.loader import parse_spec
from drake_cable.run_loop import simulate
from drake_cable.scenario import load_scenario, parse_scenario

#: A slider on a vertical prismatic joint between two cables: cable "up" collapses at q = 1
#: (its world point is 1 m above the slider's point at q = 0); cable "swivel" leaves a pulley
#: whose axis passes through the slider's point at q = -0.5.
SLIDER = {
    "name": "slider",
    "bodies": [
        {
            "name": "slider",
            "mass": 1.0,
            "inertia": [0.01, 0.01, 0.01, 0, 0, 0],
            "joint": {"type": "prismatic_z", "parent": "world", "q_initial": [0.0]},
        }
    ],
    "cables": [
        {"name": "up", "f_min": 1, "f_max": 100, "route": [{"world": [0, 0, 1]}, {"body": "slider", "point": [0, 0, 0]}]},
        {"name": "down", "f_min": 1, "f_max": 100, "route": [{"world": [0.3, 0, -1]}, {"body": "slider", "point": [0, 0, 0]}]},
        {
            "name": "swivel",
            "f_min": 1,
            "f_max": 100,
            "route": [
                {"pulley": {"point": [0.2, 0, -0.5], "axis": [1, 0, 0], "radius": 0.02}},
                {"body": "slider", "point": [0, 0, 0]},
            ],
        },
    ],
    "operational_space": {"type": "position", "body": "slider", "axes": "z"},
}  # fmt: skip


@pytest.fixture(scope="module")
def slider():
    return dc.load_robot(parse_spec(SLIDER, "slider.yaml"))


def test_the_api_names_the_cable_where_the_geometry_is_undefined(slider):
    assert slider.geometry_problem([0.0]) is None and slider.geometry_problem([0.3]) is None
    collapsed = slider.geometry_problem([1.0])
    assert "cables[0].route[1]" in collapsed and "cable 'up'" in collapsed and "zero-length" in collapsed
    on_axis = slider.geometry_problem([-0.5])
    assert "cables[2].route[1]" in on_axis and "cable 'swivel'" in on_axis and "swivel axis" in on_axis
    with pytest.raises(CableGeometryError, match="slider: cables\\[0\\].route\\[1\\]: cable 'up'"):
        slider.cable_jacobian([1.0])
    with pytest.raises(CableGeometryError, match="cable 'swivel'"):
        slider.cable_lengths([-0.5])
    assert slider.cable_lengths([1.0])[0] == 0.0  # a zero length is a length; its direction is not
    np.testing.assert_allclose(slider.cable_jacobian([0.3])[0], [-1.0])  # l = 1 - q
    assert np.all(np.isfinite(slider.cable_jacobian([0.3])))


def test_kernels_give_nan_and_never_raise(slider):
    terms = slider.tick_terms(np.array([1.0]), np.zeros(1))
    assert np.isnan(terms.L[0]).all() and np.isfinite(terms.L[1:]).all()
    D = slider.cable_jacobian_derivative(terms)
    assert np.isnan(D[:, 0, :]).all() and np.isfinite(D[:, 1:, :]).all()
    f = slider.cable_generalized_force(np.array([1.0]), np.array([0.0, 10.0, 10.0]))
    assert np.all(np.isfinite(f))  # a slack cable pulls nothing, defined or not


def test_the_controller_tick_fails_with_the_cable_named(slider):
    settings = parse_scenario("robot: bmarm\n", "s.yaml").controller
    law = ReactiveLaw(slider, settings)
    theta = np.array([0.0, np.log(1e-6), -np.inf])
    reference = np.array([0.2, 0.0, 0.0])
    assert law.step(np.array([0.2]), np.zeros(1), reference, theta).status == OK
    result = law.step(np.array([1.0]), np.zeros(1), reference, theta)
    assert result.status == GEOMETRY and "cable 'up'" in result.reason
    assert "undefined cable geometry: cables[0].route[1]: cable 'up'" in law.describe(result.status, 0)


def _scenario(tmp_path, **extra):
    (tmp_path / "slider.yaml").write_text(yaml.safe_dump(SLIDER))
    data = {"robot": "slider.yaml", "trajectory": {"shape": "hold", "duration": 0.05}, **extra}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    return load_scenario(tmp_path / "s.yaml")


def test_a_run_reaching_the_pose_ends_with_a_named_failure(tmp_path):
    built = build_closed_loop(_scenario(tmp_path))
    plant = built.plant
    context = built.initial_context
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), [1.0])  # start where "up" collapses
    result = simulate(built)
    assert not result.success
    reason = result.summary["failure_reason"]
    assert "cable 'up'" in reason and "zero-length" in reason, reason
    assert "Error" not in reason.split(":")[0] and "nan" not in reason.lower()


def test_a_scenario_starting_where_the_geometry_is_undefined_is_refused(tmp_path):
    scenario = _scenario(tmp_path, q_initial=[-0.5])
    with pytest.raises(
        dc.ScenarioError, match="q_initial: the cable geometry is undefined there.*cable 'swivel'"
    ):
        build_closed_loop(scenario)
