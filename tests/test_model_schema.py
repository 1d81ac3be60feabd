"""Model-file validation: every ModelError case names the file, the field and the problem."""

import copy

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.model.loader import load_spec, parse_spec, parse_spec_text

BASE = {
    "name": "mini",
    "bodies": [
        {
            "name": "link1",
            "mass": 1.0,
            "com": [0, 0.1, 0],
            "inertia": [0.01, 0.001, 0.01, 0, 0, 0],
            "joint": {"type": "revolute_x", "parent": "world", "q_initial": [0.1]},
        },
        {
            "name": "link2",
            "mass": 0.5,
            "com": [0, 0.1, 0],
            "inertia": [0.01, 0.001, 0.01, 0, 0, 0],
            "joint": {"type": "spherical_xyz", "parent": "link1", "location": [0, 0.2, 0]},
        },
    ],
    "cables": [
        {
            "name": "c1",
            "f_min": 1,
            "f_max": 10,
            "route": [{"world": [0, 0, 0.1]}, {"body": "link1", "point": [0, 0.1, 0]}],
        },
        {
            "name": "c2",
            "f_min": 1,
            "f_max": 10,
            "route": [{"world": [0, 0, -0.1]}, {"body": "link2", "point": [0, 0.1, 0]}],
        },
    ],
    "operational_space": {"type": "position", "body": "link2", "offset": [0, 0.2, 0], "axes": "xz"},
}


def mutated(path, value, delete=False):
    data = copy.deepcopy(BASE)
    node = data
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


def expect_error(data, field, reason):
    with pytest.raises(dc.ModelError) as info:
        parse_spec(data, "bad.yaml")
    err = info.value
    assert err.file == "bad.yaml"
    assert err.field == field, str(err)
    assert reason in err.reason, str(err)
    assert str(err).startswith(f"bad.yaml: {field}: ")


def test_base_model_is_valid():
    spec = parse_spec(BASE, "ok.yaml")
    assert (spec.n, spec.m, spec.p, spec.operational_space.dimension) == (4, 2, 0, 2)
    assert spec.coordinate_names() == ["link1.Rx", "link2.Rx", "link2.Ry", "link2.Rz"]


def test_unknown_joint_type():
    expect_error(
        mutated(["bodies", 0, "joint", "type"], "twist"), "bodies[0].joint.type", "unknown joint type 'twist'"
    )


def test_unknown_parent():
    expect_error(
        mutated(["bodies", 1, "joint", "parent"], "link9"),
        "bodies[1].joint.parent",
        "unknown parent body 'link9'",
    )


def test_unknown_cable_body():
    data = mutated(["cables", 1, "route", 1, "body"], "link7")
    expect_error(data, "cables[1].route[1].body", "unknown body 'link7'")


def test_unknown_operational_body():
    expect_error(
        mutated(["operational_space", "body"], "tool"), "operational_space.body", "unknown body 'tool'"
    )


def test_negative_mass():
    expect_error(mutated(["bodies", 0, "mass"], -1.0), "bodies[0].mass", "negative mass")


def test_inertia_with_a_negative_moment():
    expect_error(
        mutated(["bodies", 1, "inertia"], [0.01, -0.001, 0.01, 0, 0, 0]),
        "bodies[1].inertia",
        "a principal moment is negative",
    )


def test_inertia_triangle_inequality():
    expect_error(
        mutated(["bodies", 0, "inertia"], [0.01, 0.001, 0.1, 0, 0, 0]),
        "bodies[0].inertia",
        "triangle inequality",
    )


def test_inertia_as_mapping_and_products():
    spec = parse_spec(
        mutated(["bodies", 0, "inertia"], {"ixx": 0.01, "iyy": 0.001, "izz": 0.01, "ixy": 1e-4})
    )
    assert spec.bodies[0].inertia[0, 1] == pytest.approx(1e-4)


def test_f_min_greater_than_f_max():
    expect_error(mutated(["cables", 0, "f_min"], 20), "cables[0].f_min", "f_min (20.0) > f_max (10.0)")


def test_negative_f_min_cables_pull_only():
    expect_error(mutated(["cables", 0, "f_min"], -1), "cables[0].f_min", "cables can only pull")


def test_duplicate_body_names():
    expect_error(mutated(["bodies", 1, "name"], "link1"), "bodies[1].name", "duplicate body name 'link1'")


def test_duplicate_cable_names():
    expect_error(mutated(["cables", 1, "name"], "c1"), "cables[1].name", "duplicate cable name 'c1'")


def test_cycle():
    data = mutated(["bodies", 0, "joint", "parent"], "link2")
    expect_error(data, "bodies[0].joint.parent", "cycle: link1 -> link2 -> link1")


def test_self_parent_is_a_cycle():
    expect_error(mutated(["bodies", 1, "joint", "parent"], "link2"), "bodies[1].joint.parent", "cycle")


@pytest.mark.parametrize(
    "path, value, field",
    [
        (["bodies", 0, "com"], [0, 0.1], "bodies[0].com"),
        (["bodies", 1, "joint", "q_initial"], [0.0, 0.0], "bodies[1].joint.q_initial"),
        (["bodies", 1, "joint", "location"], [0, 0.2, 0, 1], "bodies[1].joint.location"),
        (["bodies", 0, "inertia"], [0.01, 0.001, 0.01], "bodies[0].inertia"),
        (["cables", 0, "route", 0, "world"], [0, 0], "cables[0].route[0].world"),
        (["operational_space", "offset"], [0.2], "operational_space.offset"),
    ],
)
def test_wrong_vector_lengths(path, value, field):
    expect_error(mutated(path, value), field, "expected")


def test_reserved_world_name():
    expect_error(mutated(["bodies", 0, "name"], "world"), "bodies[0].name", "reserved")


def test_unknown_field_is_reported():
    expect_error(mutated(["bodies", 0, "masss"], 1.0), "bodies[0].masss", "unknown field")


def test_missing_field():
    expect_error(
        mutated(["bodies", 0, "mass"], None, delete=True), "bodies[0].mass", "missing required field"
    )


def test_limits_order_and_nan():
    data = mutated(["bodies", 0, "joint", "q_max"], [0.5])
    data["bodies"][0]["joint"]["q_min"] = [1.0]
    expect_error(data, "bodies[0].joint.q_min", "exceeds")
    data = mutated(["bodies", 0, "mass"], float("nan"))
    expect_error(data, "bodies[0].mass", "finite")


def test_effort_bounds_only_on_actuated_joints():
    expect_error(
        mutated(["bodies", 0, "joint", "effort_max"], [3.0]), "bodies[0].joint.effort_max", "actuated"
    )


def test_pulley_only_first_and_needs_body_next():
    pulley = {"pulley": {"point": [0, 0, 1], "axis": [0, 0, 1], "radius": 0.05}}
    data = mutated(
        ["cables", 0, "route"], [{"world": [0, 0, 0]}, pulley, {"body": "link1", "point": [0, 0, 0]}]
    )
    expect_error(data, "cables[0].route[1].pulley", "first attachment")
    data = mutated(
        ["cables", 0, "route"], [pulley, {"world": [0, 0, 0]}, {"body": "link1", "point": [0, 0, 0]}]
    )
    expect_error(data, "cables[0].route[1]", "must be a body point")
    bad_radius = {"pulley": {"point": [0, 0, 1], "axis": [0, 0, 1], "radius": 0.0}}
    data = mutated(["cables", 0, "route"], [bad_radius, {"body": "link1", "point": [0, 0, 0]}])
    expect_error(data, "cables[0].route[0].pulley.radius", "positive")


def test_operational_axes():
    expect_error(
        mutated(["operational_space", "axes"], "xxz"), "operational_space.axes", "non-repeating subset"
    )
    expect_error(
        mutated(["operational_space", "type"], "twist"),
        "operational_space.type",
        "unknown operational space type",
    )


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(dc.ModelError, match="broken.yaml: name: not valid YAML at line 2"):
        load_spec(path)
    with pytest.raises(dc.ModelError, match="cannot read the model file"):
        load_spec(tmp_path / "missing.yaml")
    with pytest.raises(dc.ModelError, match="expected a mapping"):
        parse_spec_text("- 1\n- 2\n", "list.yaml")


def test_load_robot_on_bad_file_raises_model_error_only(tmp_path):
    import yaml

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(mutated(["bodies", 0, "mass"], -2.0)))
    with pytest.raises(dc.ModelError, match="negative mass"):
        dc.load_robot(path)


def test_massless_terminal_body_is_rejected_after_build():
    data = mutated(["bodies", 1, "mass"], 0.0)
    data["bodies"][1]["inertia"] = [0, 0, 0, 0, 0, 0]
    spec = parse_spec(data, "massless.yaml")
    with pytest.raises(dc.ModelError, match="mass matrix is not positive definite"):
        dc.load_robot(spec)


def test_bundled_models_validate():
    assert set(dc.bundled_models()) >= {"bmarm", "spiderarm", "fastkit_planar"}
    for name in ("bmarm", "spiderarm", "fastkit_planar"):
        spec = load_spec(dc.model.model_library.resolve_model_path(name))
        assert spec.name == name
        assert np.all(np.isfinite(spec.bodies[0].com))
