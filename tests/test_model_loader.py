"""Model loading: the new joint fields and types, refusals (each naming its field), cables that
coincide, robots without cables and the operational-space forms."""

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.model.loader import parse_spec
from drake_cable.rotations import rpy_to_rotation
from tests.model_cases import OPERATIONAL_SPACES, mutated, two_body_model

BASE = two_body_model("revolute_x", rotated=False)


def expect_error(data, field, *reasons):
    with pytest.raises(dc.ModelError) as info:
        parse_spec(data, "bad.yaml")
    err = info.value
    assert err.field == field, str(err)
    for reason in reasons:
        assert reason in err.reason, str(err)
    assert str(err).startswith(f"bad.yaml: {field}: ")


def test_rotation_forms():
    spec = parse_spec(mutated(BASE, ["bodies", 0, "joint", "rotation"], {"rpy": [0.1, 0.2, 0.3]}))
    np.testing.assert_allclose(spec.bodies[0].joint.rotation, rpy_to_rotation([0.1, 0.2, 0.3]))
    assert spec.bodies[0].joint.rotated
    R = rpy_to_rotation([0.4, -0.1, 2.0])
    spec = parse_spec(mutated(BASE, ["bodies", 0, "joint", "rotation"], {"matrix": (R + 1e-11).tolist()}))
    np.testing.assert_allclose(spec.bodies[0].joint.rotation, R, atol=1e-10)
    np.testing.assert_allclose(
        spec.bodies[0].joint.rotation.T @ spec.bodies[0].joint.rotation, np.eye(3), atol=1e-15
    )
    swap = [[0, 1, 0], [1, 0, 0], [0, 0, 1]]  # det -1
    expect_error(
        mutated(BASE, ["bodies", 0, "joint", "rotation"], {"matrix": swap}),
        "bodies[0].joint.rotation.matrix",
        "det",
    )
    skew = [[1, 0.01, 0], [0, 1, 0], [0, 0, 1]]
    expect_error(
        mutated(BASE, ["bodies", 0, "joint", "rotation"], {"matrix": skew}),
        "bodies[0].joint.rotation.matrix",
        "not a rotation",
    )
    both = {"rpy": [0, 0, 0], "matrix": np.eye(3).tolist()}
    expect_error(
        mutated(BASE, ["bodies", 0, "joint", "rotation"], both), "bodies[0].joint.rotation", "exactly one"
    )
    expect_error(
        mutated(BASE, ["bodies", 0, "joint", "rotation"], {"matrix": [[1, 0, 0]]}),
        "bodies[0].joint.rotation.matrix",
        "3 rows",
    )


def test_axis_rules():
    expect_error(
        mutated(BASE, ["bodies", 0, "joint", "axis"], [0, 0, 1]),
        "bodies[0].joint.axis",
        "only revolute and prismatic",
    )
    no_axis = mutated(BASE, ["bodies", 1, "joint"], {"type": "revolute", "parent": "base"})
    expect_error(no_axis, "bodies[1].joint.axis", "missing required field")
    expect_error(mutated(BASE, ["bodies", 1, "joint", "axis"], [0, 0, 0]), "bodies[1].joint.axis", "non-zero")
    spec = parse_spec(mutated(BASE, ["bodies", 1, "joint", "axis"], [0, 0, 5]))
    np.testing.assert_array_equal(spec.bodies[1].joint.axis, [0, 0, 1])


@pytest.mark.parametrize(
    "jtype, alternative",
    [
        ("S_QUATERNION", "spherical_xyz"),
        ("spherical_quaternion", "spherical_fixed_xyz"),
        ("SPATIAL_QUATERNION", "spatial_xyz"),
        ("ball", "spherical_xyz"),
        ("ball_rpy", "spherical_fixed_xyz"),
        ("quaternion_floating", "spatial_xyz"),
        ("rpy_floating", "spatial_xyz"),
        ("screw", "revolute"),
    ],
)
def test_joints_that_break_v_equals_qdot_are_refused_with_the_alternative(jtype, alternative):
    expect_error(
        mutated(BASE, ["bodies", 0, "joint", "type"], jtype),
        "bodies[0].joint.type",
        repr(jtype),
        "v = q̇",
        alternative,
    )


def test_fixed_joints_take_no_coordinates():
    fixed = {"type": "fixed", "parent": "base", "location": [0.1, 0, 0]}
    data = mutated(BASE, ["bodies", 1, "joint"], dict(fixed, q_initial=[0.1]))
    expect_error(data, "bodies[1].joint.q_initial", "expected 0 numbers")
    expect_error(
        mutated(BASE, ["bodies", 1, "joint"], dict(fixed, actuated=True)),
        "bodies[1].joint.actuated",
        "fixed joint",
    )


def test_consecutive_attachments_at_one_point_are_refused():
    route = [
        {"world": [1, 1, 1]},
        {"body": "tip", "point": [0.1, 0, 0]},
        {"body": "tip", "point": [0.1, 0, 0]},
    ]
    expect_error(
        mutated(BASE, ["cables", 0, "route"], route),
        "cables[0].route[2]",
        "'direct'",
        "route[1] and route[2]",
        "zero-length",
    )
    route = [{"world": [1, 1, 1]}, {"world": [1, 1, 1]}, {"body": "tip", "point": [0.1, 0, 0]}]
    expect_error(
        mutated(BASE, ["cables", 0, "route"], route), "cables[0].route[1]", "the world", "zero-length"
    )
    route = [{"world": [1, 1, 1]}, {"world": [2, 1, 1]}]
    expect_error(mutated(BASE, ["cables", 0, "route"], route), "cables[0].route", "at least one body")


def test_robots_without_cables_need_every_joint_actuated():
    data = mutated(BASE, ["cables"], [])
    expect_error(data, "cables", "every joint directly actuated", "base.Rx", "tip.R")
    del data["cables"]
    expect_error(data, "cables", "not actuated: base.Rx, tip.R")
    data["bodies"][0]["joint"]["actuated"] = True
    data["bodies"][1]["joint"]["actuated"] = True
    robot = dc.load_robot(parse_spec(data))
    assert (robot.m, robot.p, robot.n) == (0, 2, 2)
    t = robot.tick_terms(robot.q_initial + 0.1, np.ones(2))
    assert t.L.shape == (0, 2) and t.lengths.shape == (0,) and t.cable_segments.shape == (0, 2, 3)
    np.testing.assert_array_equal(t.B, np.eye(2))
    np.testing.assert_array_equal(robot.cable_generalized_force(robot.q_initial, np.zeros(0)), 0.0)


@pytest.mark.parametrize("name", sorted(OPERATIONAL_SPACES))
def test_operational_space_forms(name):
    spec = parse_spec(two_body_model("spatial_xyz", operational_space=OPERATIONAL_SPACES[name]))
    expected = {
        "position": 3,
        "position_xz": 2,
        "pose": 6,
        "pose_subset": 4,
        "orientation": 3,
        "orientation_pitch": 1,
        "points": 6,
    }
    assert spec.operational_space.dimension == expected[name]


def test_operational_space_refusals():
    def op(data):
        return mutated(BASE, ["operational_space"], data)

    expect_error(
        op({"type": "orientation", "body": "tip", "offset": [0, 0, 0]}),
        "operational_space.offset",
        "not a field of a orientation space",
    )
    expect_error(
        op({"type": "pose", "body": "tip", "angles": ["roll", "roll"]}),
        "operational_space.angles",
        "non-repeating",
    )
    expect_error(
        op({"type": "pose", "body": "tip", "angles": ["heading"]}), "operational_space.angles", "subset of"
    )
    expect_error(op({"type": "points", "points": []}), "operational_space.points", "at least 1")
    points = {"type": "points", "points": [{"body": "tip"}, {"body": "nose"}]}
    expect_error(op(points), "operational_space.points[1].body", "unknown body 'nose'")
    expect_error(
        op({"type": "points", "body": "tip"}), "operational_space.body", "not a field of a points space"
    )
    expect_error(
        op({"type": "twist", "body": "tip"}), "operational_space.type", "position, pose, orientation, points"
    )
    fixed_world = mutated(
        BASE,
        ["bodies"],
        BASE["bodies"] + [{"name": "stand", "mass": 0, "joint": {"type": "fixed", "parent": "world"}}],
    )
    expect_error(
        mutated(fixed_world, ["operational_space", "body"], "stand"),
        "operational_space.body",
        "fixed to the world",
    )


def test_every_body_fixed_is_refused():
    data = mutated(
        BASE,
        ["bodies"],
        [
            {
                "name": "stand",
                "mass": 1,
                "inertia": [1, 1, 1, 0, 0, 0],
                "joint": {"type": "fixed", "parent": "world"},
            }
        ],
    )
    expect_error(data, "bodies", "every body is fixed")
