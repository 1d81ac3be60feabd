"""Models whose bodies come from a Drake-parsed URDF/SDFormat file: the converted robot has the
dynamics of the plant Drake parses from the same file, the shipped acrobot example holds its
start pose, and every refusal is a ModelError naming the file and what is wrong."""

import shutil

import numpy as np
import pytest
import yaml
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

import drake_cable as dc
from drake_cable.model.loader import load_spec, parse_spec
from drake_cable.model.statics import minimum_norm_actuation
from tests.conftest import TEST_MODELS
from tests.model_cases import random_states

PLANAR = TEST_MODELS / "planar_arm.urdf"
BALL = TEST_MODELS / "ball_arm.urdf"
HEAD = TEST_MODELS / "universal_head.sdf"
MJCF = TEST_MODELS / "mjcf_arm.xml"
ACROBOT = "package://drake/examples/acrobot/Acrobot.urdf"


def planar_model(file=PLANAR, **multibody):
    return {
        "name": "planar_arm",
        "multibody": {"file": str(file), **multibody},
        "cables": [
            {
                "name": "a",
                "f_max": 100,
                "route": [{"world": [2, 1, 2]}, {"body": "arm", "point": [0, 0, -0.3]}],
            },
            {
                "name": "b",
                "f_max": 100,
                "route": [{"world": [-2, 1, 2]}, {"body": "ball_link", "point": [0.1, 0, 0]}],
            },
        ],
        "operational_space": {"type": "pose", "body": "ball_link", "offset": [0.1, 0, 0]},
    }


def head_model():
    return {
        "name": "head",
        "multibody": {"file": str(HEAD), "segments": {"jaw": [[0, 0, 0], [0.1, 0, 0]]}},
        "cables": [
            {
                "name": "a",
                "f_max": 100,
                "route": [{"world": [1, 1, 2]}, {"body": "head", "point": [0, 0.05, 0.1]}],
            },
            {
                "name": "b",
                "f_max": 100,
                "route": [{"body": "post", "point": [0.3, 0, 0]}, {"body": "tip", "point": [0, 0.02, 0]}],
            },
        ],
        "operational_space": {
            "type": "points",
            "points": [{"body": "tip"}, {"body": "jaw", "offset": [0, 0.1, 0]}],
        },
    }


def mjcf_model():
    return {
        "name": "mjcf_arm",
        "multibody": {"file": str(MJCF), "joints": {"shoulder": {"q_initial": [0.2]}}},
        "cables": [
            {
                "name": "a",
                "f_max": 100,
                "route": [{"world": [1, 0, 2]}, {"body": "lower", "point": [0, 0, -0.2]}],
            },
            {
                "name": "b",
                "f_max": 100,
                "route": [{"world": [-1, 0.5, 0]}, {"body": "slider", "point": [0, 0.1, 0]}],
            },
        ],
        "operational_space": {"type": "position", "body": "slider"},
    }


def drake_parse(file):
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    parser.package_map().Remove("drake_models")
    parser.AddModels(url=file) if str(file).startswith("package://") else parser.AddModels(str(file))
    plant.Finalize()
    return plant


def drake_index(robot, plant):
    """Drake position index (in the file's own plant) of each model coordinate."""
    index = []
    for body in robot.spec.bodies:
        joint = plant.GetJointByName(body.joint.name)
        index.extend(joint.position_start() + np.arange(body.joint.dofs))
    return np.array(index)


@pytest.mark.parametrize("model", [planar_model, head_model, mjcf_model])
def test_dynamics_equal_those_of_the_plant_drake_parses(model):
    data = model()
    robot = dc.load_robot(parse_spec(data, "mb.yaml"))
    plant = drake_parse(data["multibody"]["file"])
    ctx = plant.CreateDefaultContext()
    index = drake_index(robot, plant)
    assert (
        sorted(index) == list(range(plant.num_positions()))
        and plant.num_positions() == plant.num_velocities()
    )
    for q, v in random_states(robot, seed=41):
        qd = np.empty(robot.n)
        qd[index] = q
        vd = np.empty(robot.n)
        vd[index] = v
        plant.SetPositions(ctx, qd)
        plant.SetVelocities(ctx, vd)
        M = plant.CalcMassMatrix(ctx)[np.ix_(index, index)]
        np.testing.assert_allclose(robot.mass_matrix(q), M, atol=1e-12)
        np.testing.assert_allclose(robot.bias(q, v), plant.CalcBiasTerm(ctx)[index], atol=1e-12)
        np.testing.assert_allclose(
            robot.gravity(q), -plant.CalcGravityGeneralizedForces(ctx)[index], atol=1e-12
        )
        t = robot.tick_terms(q, v)
        for i in range(robot.m):  # each cable's distal point, given in the file's link frame
            original = data["cables"][i]["route"][-1]
            frame = plant.GetFrameByName(original["body"])
            P = plant.CalcPointsPositions(
                ctx, frame, np.reshape(original["point"], (3, 1)), plant.world_frame()
            )[:, 0]
            last = int(np.flatnonzero(robot.cable_tables.point_cable == i)[-1])
            np.testing.assert_allclose(t.cable_points[last], P, atol=1e-12)


def test_conversion_of_the_parsed_joints():
    spec = parse_spec(planar_model(joints={"arm_slide": {"actuated": True}}), "mb.yaml")
    types = {b.name: (b.joint.type, b.joint.name) for b in spec.bodies}
    assert types == {
        "slider": ("planar_xy", "base_planar"),
        "arm": ("prismatic", "arm_slide"),
        "ball_link": ("revolute", "wrist"),
    }
    arm = spec.bodies[1].joint
    np.testing.assert_allclose(arm.axis, np.array([1, 1, 0]) / np.sqrt(2))
    np.testing.assert_array_equal(arm.q_min, [-0.5])
    np.testing.assert_array_equal(arm.effort_max, [30.0])  # the file's actuator limit
    assert spec.bodies[0].joint.rotated
    head = parse_spec(head_model(), "mb.yaml")
    assert [b.joint.type for b in head.bodies] == ["universal_xy", "revolute"]
    assert {"post", "head", "jaw", "tip"} <= set(head.frames)  # welded base, link frames, named frame
    assert head.frames["post"].body == "world"
    assert head.bodies[1].segment is not None


def test_acrobot_example_loads_and_holds_its_start_pose():
    spec = load_spec(dc.model.model_library.resolve_model_path("acrobot_cables"))
    robot = dc.load_robot(spec)
    assert (robot.n, robot.m, robot.p, robot.r) == (2, 4, 0, 2)
    assert robot.coordinate_names == ["upper_link.R", "lower_link.R"]
    a = minimum_norm_actuation(robot, robot.q_initial)
    assert a is not None
    a_min, a_max = robot.actuation_bounds()
    assert np.all(a >= a_min - 1e-9) and np.all(a <= a_max + 1e-9)
    np.testing.assert_allclose(
        robot.actuation_matrix(robot.q_initial) @ a, robot.gravity(robot.q_initial), atol=1e-8
    )
    # the hand frame of the file: 2.1 m below the elbow along the lower link
    q = robot.q_initial
    s, c = np.sin(q[0]), np.cos(q[0])
    s2, c2 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    np.testing.assert_allclose(robot.operational_coordinates(q), [-s - 2.1 * s2, -c - 2.1 * c2], atol=1e-12)
    plant = drake_parse(ACROBOT)
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    np.testing.assert_allclose(robot.mass_matrix(q), plant.CalcMassMatrix(ctx), atol=1e-12)


def test_relative_paths_are_relative_to_the_model_file(tmp_path):
    shutil.copy(PLANAR, tmp_path / "arm.urdf")
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(planar_model(file="arm.urdf")))
    assert load_spec(tmp_path / "m.yaml").n == 5


def expect_error(data, field, *reasons):
    with pytest.raises(dc.ModelError) as info:
        parse_spec(data, "bad.yaml")
    assert info.value.field == field, str(info.value)
    for reason in reasons:
        assert reason in info.value.reason, str(info.value)


def test_refusals_name_the_file_and_the_problem(tmp_path):
    expect_error(
        planar_model(file=BALL),
        "multibody.file",
        "'wrist'",
        "ball_rpy",
        "spherical_fixed_xyz",
        "multibody.joints.wrist.type",
    )
    spec = parse_spec(planar_model(file=BALL, joints={"wrist": {"type": "spherical_fixed_xyz"}}), "ok.yaml")
    assert spec.bodies[2].joint.type == "spherical_fixed_xyz" and spec.n == 7
    expect_error(
        planar_model(file="package://drake_models/iiwa_description/urdf/iiwa14.urdf"),
        "multibody.file",
        "downloaded",
    )
    expect_error(planar_model(file=tmp_path / "none.urdf"), "multibody.file", "no such file")
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'></robot>")
    expect_error(planar_model(file=broken), "multibody.file", "broken.urdf: not well-formed XML at line 1")
    broken.write_text("<robot name='x'><link name='a'/><joint name='j'/></robot>")
    expect_error(planar_model(file=broken), "multibody.file", "Drake cannot parse")
    hostile = tmp_path / "hostile.urdf"  # the XML limits of every model input (safe_xml)
    hostile.write_text('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaa">]><robot name="&a;"/>')
    expect_error(
        planar_model(file=hostile), "multibody.file", "hostile.urdf", "entity declarations are refused"
    )
    floating = tmp_path / "floating.urdf"
    text = PLANAR.read_text()
    start, end = text.index('  <joint name="base_planar"'), text.index('  <joint name="arm_slide"')
    floating.write_text(text[:start] + text[end:])
    expect_error(planar_model(file=floating), "multibody.file", "'slider' has no joint")
    expect_error(planar_model(model_instance="other"), "multibody.model_instance", "no model 'other'")
    expect_error(
        planar_model(joints={"elbow": {"q_initial": [0]}}), "multibody.joints.elbow", "no joint 'elbow'"
    )
    expect_error(
        planar_model(joints={"wrist": {"q_initial": [0, 1]}}),
        "multibody.joints.wrist.q_initial",
        "expected 1 numbers",
    )
    expect_error(
        planar_model(segments={"nose": [[0, 0, 0], [1, 0, 0]]}), "multibody.segments.nose", "no body or frame"
    )
    both = dict(planar_model(), bodies=[])
    expect_error(both, "bodies", "either bodies or multibody")
