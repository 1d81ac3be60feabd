"""Checks at q_initial: a positive definite mass matrix (the message names the coordinates) and
defined cable geometry (zero-length segments, swivel pulleys), each naming cable and attachments."""

import pytest

import drake_cable as dc
from drake_cable.model.loader import parse_spec
from tests.model_cases import mutated, two_body_model

BASE = two_body_model("revolute_x", rotated=False)


def expect_error(data, field, *reasons):
    spec = parse_spec(data, "bad.yaml")
    with pytest.raises(dc.ModelError) as info:
        dc.load_robot(spec)
    assert info.value.field == field, str(info.value)
    for reason in reasons:
        assert reason in info.value.reason, str(info.value)
    assert str(info.value).startswith(f"bad.yaml: {field}: ")


def test_a_segment_of_zero_length_at_q_initial():
    # base's point [0.1, 0, 0.2] sits at world (0.2, -0.2, 0.6) at q = 0 (location [0.1, -0.2, 0.4])
    route = [{"world": [0.2, -0.2, 0.6]}, {"body": "base", "point": [0.1, 0.0, 0.2]}]
    expect_error(
        mutated(BASE, ["cables", 0, "route"], route),
        "cables[0].route[1]",
        "'direct'",
        "route[0] and route[1] coincide at q_initial",
    )
    route = [
        {"world": [1, 1, 1]},
        {"body": "base", "point": [0.2, 0.1, 0.3]},
        {"body": "tip", "point": [0, 0, 0]},
    ]
    expect_error(
        mutated(BASE, ["cables", 0, "route"], route), "cables[0].route[2]", "route[1] and route[2] coincide"
    )


def test_a_swivel_pulley_on_its_body_point_or_axis():
    # the tip joint point is world (0.3, -0.1, 0.7) at q = 0
    on_point = {"pulley": {"point": [0.3, -0.1, 0.7], "axis": [0, 0, 1], "radius": 0.05}}
    route = [on_point, {"body": "tip", "point": [0, 0, 0]}]
    expect_error(
        mutated(BASE, ["cables", 2, "route"], route), "cables[2].route[1]", "'swivel'", "swivel axis"
    )
    on_axis = {"pulley": {"point": [0.3, -0.1, 2.0], "axis": [0, 0, 1], "radius": 0.05}}
    expect_error(
        mutated(BASE, ["cables", 2, "route"], [on_axis, route[1]]), "cables[2].route[1]", "swivel axis"
    )
    inside = {"pulley": {"point": [0.33, -0.1, 0.7], "axis": [0, 0, 1], "radius": 0.05}}
    expect_error(
        mutated(BASE, ["cables", 2, "route"], [inside, route[1]]), "cables[2].route[1]", "inside the pulley"
    )


def test_mass_matrix_message_names_the_coordinates_without_inertia():
    data = mutated(BASE, ["bodies", 1, "mass"], 0.0)
    data["bodies"][1]["inertia"] = [0, 0, 0, 0, 0, 0]
    expect_error(
        data, "bodies", "not positive definite at q_initial", "along tip.R", "no inertia about its axis"
    )
    # a thin rod about its own axis: valid inertia, but the joint turning it moves nothing
    rod = mutated(BASE, ["bodies", 1, "inertia"], [0.0, 0.001, 0.001, 0, 0, 0])
    rod["bodies"][1]["com"] = [0.0, 0.0, 0.0]
    rod["bodies"][1]["joint"] = {"type": "revolute_x", "parent": "base", "location": [0.2, 0.1, 0.3]}
    expect_error(rod, "bodies", "along tip.Rx")
