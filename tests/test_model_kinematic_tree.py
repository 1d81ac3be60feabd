"""The kinematic tree and the compiled kinematics for every joint type (rotated joint frames,
arbitrary axes): body poses against hand-written joint formulas (CASPR's definitions) and
against Drake's plant; cable lengths, L, x, J, J̇q̇ against the plant (1e-12) and against
central finite differences; ∂L/∂q and −Lᵀf from the compiled kernels."""

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.model.joint_types import JOINT_TYPES, coordinate_labels
from drake_cable.model.kinematic_tree import build_kinematic_tree
from drake_cable.model.loader import parse_spec
from drake_cable.rotations import axis_angle_rotation, rpy_to_rotation
from tests.model_cases import AXIS, RPY, all_joint_cases, body_poses_from_plant, random_states

CASES = all_joint_cases()
TOL = 1e-12


def Rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


_U = np.array(AXIS) / np.linalg.norm(AXIS)
_I = np.eye(3)
_0 = np.zeros(3)

#: Joint type → (R_j(q), t_j(q)) as CASPR defines them: the translation in the joint frame's
#: axes, applied before the rotation; written independently of the stack table.
SEMANTICS = {
    "revolute_x": lambda q: (Rx(q[0]), _0),
    "revolute_y": lambda q: (Ry(q[0]), _0),
    "revolute_z": lambda q: (Rz(q[0]), _0),
    "revolute": lambda q: (axis_angle_rotation(_U, q[0]), _0),
    "prismatic_x": lambda q: (_I, np.array([q[0], 0, 0])),
    "prismatic_y": lambda q: (_I, np.array([0, q[0], 0])),
    "prismatic_z": lambda q: (_I, np.array([0, 0, q[0]])),
    "prismatic": lambda q: (_I, _U * q[0]),
    "prismatic_xy": lambda q: (_I, np.array([q[0], q[1], 0])),
    "prismatic_xz": lambda q: (_I, np.array([q[0], 0, q[1]])),
    "prismatic_yz": lambda q: (_I, np.array([0, q[0], q[1]])),
    "prismatic_xyz": lambda q: (_I, np.array(q[:3])),
    "universal_xy": lambda q: (Rx(q[0]) @ Ry(q[1]), _0),
    "universal_xz": lambda q: (Rx(q[0]) @ Rz(q[1]), _0),
    "universal_yz": lambda q: (Ry(q[0]) @ Rz(q[1]), _0),
    "spherical_xyz": lambda q: (Rx(q[0]) @ Ry(q[1]) @ Rz(q[2]), _0),
    "spherical_fixed_xyz": lambda q: (Rz(q[2]) @ Ry(q[1]) @ Rx(q[0]), _0),
    "planar_xy": lambda q: (Rz(q[2]), np.array([q[0], q[1], 0])),
    "planar_xz": lambda q: (Ry(q[2]), np.array([q[0], 0, q[1]])),
    "planar_yz": lambda q: (Rx(q[2]), np.array([0, q[0], q[1]])),
    "spatial_xyz": lambda q: (Rx(q[3]) @ Ry(q[4]) @ Rz(q[5]), np.array(q[:3])),
}


@pytest.fixture(scope="module")
def robots():
    return {name: dc.load_robot(parse_spec(data, f"{name}.yaml")) for name, data in CASES.items()}


def test_every_joint_type_has_a_semantics_and_a_case():
    assert set(SEMANTICS) == set(JOINT_TYPES)
    assert {name.rsplit("_", 1)[0] for name in CASES} == set(JOINT_TYPES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_body_poses_follow_the_joint_definitions(robots, name):
    robot = robots[name]
    jtype = robot.spec.bodies[0].joint.type
    rotated = name.endswith("_rotated")
    R_PF = rpy_to_rotation(RPY) if rotated else np.eye(3)
    tip = robot.spec.bodies[1].joint
    k = robot.spec.bodies[0].joint.dofs
    for q, _ in random_states(robot, seed=11):
        R_j, t_j = SEMANTICS[jtype](q[:k])
        R_base = R_PF @ R_j
        p_base = np.array([0.1, -0.2, 0.4]) + R_PF @ t_j
        R_tip = R_base @ tip.rotation @ axis_angle_rotation(tip.axis, q[k])
        p_tip = p_base + R_base @ tip.location
        R, p, _, _ = robot.joint_kinematics(q)
        joints = robot.kinematic_tree.body_joint
        np.testing.assert_allclose(R[joints[0]], R_base, atol=TOL)
        np.testing.assert_allclose(p[joints[0]], p_base, atol=TOL)
        np.testing.assert_allclose(R[joints[1]], R_tip, atol=TOL)
        np.testing.assert_allclose(p[joints[1]], p_tip, atol=TOL)
        drake = body_poses_from_plant(robot, q)
        np.testing.assert_allclose(drake["base"][:, :3], R_base, atol=TOL)
        np.testing.assert_allclose(drake["tip"][:, 3], p_tip, atol=TOL)


@pytest.mark.parametrize("name", sorted(CASES))
def test_compiled_kinematics_match_the_plant(robots, name):
    robot = robots[name]
    for q, v in random_states(robot, seed=12):
        t = robot.tick_terms(q, v)
        scale = max(1.0, np.abs(t.L).max())
        np.testing.assert_allclose(t.lengths, robot.cable_lengths(q), atol=TOL, rtol=0)
        np.testing.assert_allclose(t.L, robot.cable_jacobian(q), atol=TOL * scale, rtol=0)
        np.testing.assert_allclose(t.x, robot.operational_coordinates(q), atol=TOL, rtol=0)
        np.testing.assert_allclose(t.J, robot.operational_jacobian(q), atol=TOL, rtol=0)
        np.testing.assert_allclose(t.Jdot_v, robot.operational_bias(q, v), atol=TOL, rtol=0)
        np.testing.assert_allclose(t.link_segments, robot.link_segments(q), atol=TOL, rtol=0)
        f = np.linspace(5.0, 20.0, robot.m)
        np.testing.assert_allclose(robot.cable_generalized_force(q, f), -t.L.T @ f, atol=1e-10, rtol=0)


@pytest.mark.parametrize("name", sorted(CASES))
def test_cable_and_operational_jacobians_match_central_differences(robots, name):
    robot = robots[name]
    h = 1e-6
    for q, v in random_states(robot, seed=13, count=5):
        E = np.eye(robot.n)
        L_fd = np.column_stack(
            [(robot.cable_lengths(q + h * e) - robot.cable_lengths(q - h * e)) / (2 * h) for e in E]
        )
        t = robot.tick_terms(q, v)
        np.testing.assert_allclose(t.L, L_fd, atol=1e-7)
        x_fd = np.column_stack(
            [
                (robot.operational_coordinates(q + h * e) - robot.operational_coordinates(q - h * e))
                / (2 * h)
                for e in E
            ]
        )
        np.testing.assert_allclose(t.J[:3], x_fd[:3], atol=1e-7)  # the point rows
        Jdot = (robot.operational_jacobian(q + h * v) - robot.operational_jacobian(q - h * v)) / (2 * h)
        np.testing.assert_allclose(t.Jdot_v, Jdot @ v, atol=1e-6)


@pytest.mark.parametrize("name", ["spherical_fixed_xyz_rotated", "prismatic_rotated", "universal_yz_rotated"])
def test_cable_jacobian_derivative_matches_central_differences(robots, name):
    robot = robots[name]
    h = 1e-6
    for q, _ in random_states(robot, seed=14, count=5):
        D = robot.cable_jacobian_derivative(robot.tick_terms(q, np.zeros(robot.n)))
        fd = np.array(
            [
                (robot.cable_jacobian(q + h * e) - robot.cable_jacobian(q - h * e)) / (2 * h)
                for e in np.eye(robot.n)
            ]
        )
        assert np.abs(D - fd).max() < 1e-7 * max(1.0, np.abs(fd).max())


def test_tree_tables_of_a_permuted_stack():
    """spherical_fixed_xyz: q = (α, β, γ) but the stack is Rz(γ) → Ry(β) → Rx(α)."""
    spec = parse_spec(CASES["spherical_fixed_xyz_rotated"])
    tree = build_kinematic_tree(spec)
    assert tree.n == 4
    np.testing.assert_array_equal(tree.parent, [1, 2, -1, 0])
    np.testing.assert_array_equal(tree.body_joint, [0, 3])
    np.testing.assert_array_equal(tree.order, [2, 1, 0, 3])
    np.testing.assert_array_equal(tree.rotated, [False, False, True, True])
    np.testing.assert_allclose(tree.rotation[2], rpy_to_rotation(RPY))
    np.testing.assert_allclose(tree.axis[:3], [[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    assert tree.ancestor_or_self[2, 0] and not tree.ancestor_or_self[0, 2]
    assert coordinate_labels("spherical_fixed_xyz") == ["Rx", "Ry", "Rz"]
    assert spec.coordinate_names()[:3] == ["base.Rx", "base.Ry", "base.Rz"]
    with pytest.raises(ValueError):
        tree.parent[0] = 5  # frozen arrays


def test_bundled_robots_have_unrotated_axis_aligned_trees(robots):
    for name in ("bmarm", "spiderarm", "fastkit_planar"):
        tree = dc.load_robot(name).kinematic_tree
        assert not tree.rotated.any()
        assert set(np.abs(tree.axis).sum(axis=1)) == {1.0}
