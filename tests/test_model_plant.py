"""The plant builder: M, C, G of models with rotated joint frames and arbitrary axes against
plants built by hand with pydrake (the joints written out as Drake joints)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)

import drake_cable as dc
from drake_cable.model.loader import parse_spec
from tests.model_cases import AXIS, RPY, random_states, two_body_model


def _inertia(body):
    I = body["inertia"]
    return SpatialInertia.MakeFromCentralInertia(
        body["mass"], body["com"], RotationalInertia(I[0], I[1], I[2], I[3], I[4], I[5])
    )


def hand_built(model: dict, base_stack):
    """A plant with the model's two bodies; ``base_stack`` lists the base joint's single-DoF
    joints (Drake class, axis, model coordinate) from the world side."""
    plant = MultibodyPlant(0.0)
    base, tip = model["bodies"]
    frame = plant.AddFrame(
        FixedOffsetFrame(
            "F", plant.world_frame(), RigidTransform(RollPitchYaw(RPY), base["joint"]["location"])
        )
    )
    coordinate_joints = {}
    for i, (cls, axis, coordinate) in enumerate(base_stack):
        last = i == len(base_stack) - 1
        body = plant.AddRigidBody(f"b{i}", _inertia(base) if last else SpatialInertia.Zero())
        coordinate_joints[coordinate] = plant.AddJoint(
            cls(f"j{i}", frame, body.body_frame(), np.asarray(axis, float))
        )
        frame = body.body_frame()
    t = tip["joint"]
    tip_frame = plant.AddFrame(
        FixedOffsetFrame("T", frame, RigidTransform(RollPitchYaw(t["rotation"]["rpy"]), t["location"]))
    )
    tip_body = plant.AddRigidBody("tip", _inertia(tip))
    coordinate_joints[len(base_stack)] = plant.AddJoint(
        RevoluteJoint("jt", tip_frame, tip_body.body_frame(), np.asarray(t["axis"], float))
    )
    plant.Finalize()
    index = np.array([coordinate_joints[k].position_start() for k in range(len(base_stack) + 1)])
    return plant, index


CASES = {
    "spherical_fixed_xyz": [
        (RevoluteJoint, [0, 0, 1], 2),
        (RevoluteJoint, [0, 1, 0], 1),
        (RevoluteJoint, [1, 0, 0], 0),
    ],
    "prismatic": [(PrismaticJoint, AXIS, 0)],
    "planar_yz": [
        (PrismaticJoint, [0, 1, 0], 0),
        (PrismaticJoint, [0, 0, 1], 1),
        (RevoluteJoint, [1, 0, 0], 2),
    ],
    "universal_xz": [(RevoluteJoint, [1, 0, 0], 0), (RevoluteJoint, [0, 0, 1], 1)],
}


@pytest.mark.parametrize("jtype", sorted(CASES))
def test_dynamics_of_rotated_frames_match_a_hand_built_plant(jtype):
    model = two_body_model(jtype, rotated=True)
    model["bodies"][1]["joint"]["axis"] = list(
        np.array(model["bodies"][1]["joint"]["axis"]) / np.linalg.norm(model["bodies"][1]["joint"]["axis"])
    )
    robot = dc.load_robot(parse_spec(model, f"{jtype}.yaml"))
    plant, index = hand_built(model, CASES[jtype])
    ctx = plant.CreateDefaultContext()
    for q, v in random_states(robot, seed=51):
        qd, vd = np.empty(robot.n), np.empty(robot.n)
        qd[index], vd[index] = q, v
        plant.SetPositions(ctx, qd)
        plant.SetVelocities(ctx, vd)
        M = plant.CalcMassMatrix(ctx)[np.ix_(index, index)]
        np.testing.assert_allclose(robot.mass_matrix(q), M, atol=1e-12)
        np.testing.assert_allclose(robot.bias(q, v), plant.CalcBiasTerm(ctx)[index], atol=1e-12)
        np.testing.assert_allclose(
            robot.gravity(q), -plant.CalcGravityGeneralizedForces(ctx)[index], atol=1e-12
        )
        X = plant.GetBodyByName("tip").EvalPoseInWorld(ctx).GetAsMatrix34()
        R, p, _, _ = robot.joint_kinematics(q)
        k = robot.kinematic_tree.joint_of("tip")
        np.testing.assert_allclose(np.hstack([R[k], p[k][:, None]]), X, atol=1e-12)


def test_permuted_stack_maps_coordinates():
    robot = dc.load_robot(parse_spec(two_body_model("spherical_fixed_xyz"), "s.yaml"))
    assert not robot.info.identity  # Drake numbers Rz first; the model keeps (α, β, γ)
    np.testing.assert_array_equal(robot.info.q_index, [2, 1, 0, 3])
