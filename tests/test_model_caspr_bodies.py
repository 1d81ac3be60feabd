"""CASPR links → bodies: every CASPR joint type against CASPR's own kinematic rule, inertias,
names, limits, and the refusals (each naming the file, the element and the fault)."""

import numpy as np
import pytest
import yaml
from pydrake.math import RollPitchYaw, RotationMatrix

from drake_cable.model.caspr import CasprImportError, import_caspr_folder
from tests.caspr_fixtures import cable_set, four_cables, link, op_set, position, write_model


def Rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def R_axis(axis, t):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    A = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * A + (1 - np.cos(t)) * A @ A


AXIS = (1.0, 2.0, 2.0)
# CASPR's joint rule, written from its definitions: (dofs, rotation R_pe(q), translation in parent axes t(q)).
CASPR_JOINTS = {
    "R_X": (1, lambda q: Rx(q[0]), lambda q: np.zeros(3)),
    "R_Y": (1, lambda q: Ry(q[0]), lambda q: np.zeros(3)),
    "R_Z": (1, lambda q: Rz(q[0]), lambda q: np.zeros(3)),
    "R_AXIS": (1, lambda q: R_axis(AXIS, q[0]), lambda q: np.zeros(3)),
    "P_X": (1, lambda q: np.eye(3), lambda q: np.array([q[0], 0, 0])),
    "P_AXIS": (1, lambda q: np.eye(3), lambda q: q[0] * np.array(AXIS) / 3.0),
    "P_XY": (2, lambda q: np.eye(3), lambda q: np.array([q[0], q[1], 0])),
    "P_XZ": (2, lambda q: np.eye(3), lambda q: np.array([q[0], 0, q[1]])),
    "T_XYZ": (3, lambda q: np.eye(3), lambda q: np.array(q[:3])),
    "U_XY": (2, lambda q: Rx(q[0]) @ Ry(q[1]), lambda q: np.zeros(3)),
    "U_XZ": (2, lambda q: Rx(q[0]) @ Rz(q[1]), lambda q: np.zeros(3)),
    "U_YZ": (2, lambda q: Ry(q[0]) @ Rz(q[1]), lambda q: np.zeros(3)),
    "S_EULER_XYZ": (3, lambda q: Rx(q[0]) @ Ry(q[1]) @ Rz(q[2]), lambda q: np.zeros(3)),
    "S_FIXED_XYZ": (3, lambda q: Rz(q[2]) @ Ry(q[1]) @ Rx(q[0]), lambda q: np.zeros(3)),
    "SPATIAL_EULER_XYZ": (6, lambda q: Rx(q[3]) @ Ry(q[4]) @ Rz(q[5]), lambda q: np.array(q[:3])),
    "PLANAR_XY": (3, lambda q: Rz(q[2]), lambda q: np.array([q[0], q[1], 0])),
    "PLANAR_XZ": (3, lambda q: Ry(q[2]), lambda q: np.array([q[0], 0, q[1]])),
    "PLANAR_YZ": (3, lambda q: Rx(q[2]), lambda q: np.array([0, q[0], q[1]])),
}
LOCATION = (0.1, -0.2, 0.3)
OFFSET = (0.05, 0.2, -0.1)


def _import(tmp_path, links, **kwargs):
    folder = write_model(tmp_path / "model", links, **kwargs)
    return import_caspr_folder(folder, tmp_path / "out.yaml")


@pytest.mark.parametrize("caspr_type", sorted(CASPR_JOINTS))
def test_every_joint_type_moves_the_link_as_caspr_does(tmp_path, caspr_type):
    n, rotation, translation = CASPR_JOINTS[caspr_type]
    extra = f'axis="{" ".join(map(str, AXIS))}"' if caspr_type.endswith("AXIS") else ""
    links = [
        link(
            1, caspr_type, q_initial=[0.1] * n, q_min=[-2] * n, q_max=[2] * n, location=LOCATION, extra=extra
        )
    ]
    pose = op_set("pose", [position(1, OFFSET, "xyzabg", tag="pose_euler_xyz")])
    report = _import(tmp_path, links, op_sets=[pose], default_op_set="pose")
    robot = report.robot
    assert robot.n == n and robot.r == 6
    rng = np.random.default_rng(7)
    for q in [robot.q_initial] + [rng.uniform(-0.6, 0.6, n) for _ in range(3)]:
        R = rotation(q)
        expected = np.concatenate(
            [np.array(LOCATION) + translation(q) + R @ OFFSET, RollPitchYaw(RotationMatrix(R)).vector()]
        )
        np.testing.assert_allclose(robot.operational_coordinates(q), expected, atol=1e-12)


def test_body_fields_come_from_the_link(tmp_path):
    links = [
        link(
            1,
            "S_EULER_XYZ",
            name="Upper Arm",
            q_initial=[0.1, 0, 0],
            q_min=[-1] * 3,
            q_max=[1] * 3,
            end=(0, 0.4, 0),
        ),
        link(
            2,
            "R_X",
            name="Upper Arm",
            parent=1,
            location=(0, 0.4, 0),
            q_initial=[-0.2],
            q_min=[-1],
            q_max=[1],
        ),
    ]
    report = _import(tmp_path, links, sets=[cable_set("main", four_cables(1) + four_cables(2))])
    data = yaml.safe_load(report.out.read_text())
    first, second = data["bodies"]
    assert first["name"] == "upper_arm_link_1" and second["name"] == "upper_arm_link_2"
    assert second["joint"] == {
        "type": "revolute_x",
        "parent": "upper_arm_link_1",
        "location": [0, 0.4, 0],
        "q_initial": [-0.2],
        "q_min": [-1],
        "q_max": [1],
    }
    assert first["segment"] == [[0, 0, 0], [0, 0.4, 0]]
    assert first["inertia"] == [0.1, 0.1, 0.1, 0, 0, 0] and first["com"] == [0, 0.1, 0]
    assert "link names made identifiers" in report.out.read_text()


def test_missing_limits_take_caspr_defaults_and_actuated_joints_are_unbounded(tmp_path):
    links = [link(1, "PLANAR_XY", q_initial=[0, 0, 0], extra='actuated="true"')]
    report = _import(tmp_path, links, sets=[cable_set("main", [])])
    np.testing.assert_array_equal(report.robot.q_min, [-np.inf, -np.inf, -np.pi])
    np.testing.assert_array_equal(report.robot.q_max, [np.inf, np.inf, np.pi])
    assert report.robot.p == 3 and report.robot.m == 0
    np.testing.assert_array_equal(report.robot.actuation_bounds()[1], [np.inf] * 3)
    text = report.out.read_text()
    assert "CASPR's defaults" in text and "efforts unbounded" in text


def test_inertia_about_the_joint_is_moved_to_the_com(tmp_path):
    com = np.array([0.0, 0.1, 0.05])
    central = np.diag([0.02, 0.03, 0.04])
    about_joint = central + 2.0 * (com @ com * np.eye(3) - np.outer(com, com))
    I = about_joint
    links = [
        link(
            1,
            "S_EULER_XYZ",
            mass=2.0,
            com=com,
            ref="joint",
            inertia=(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]),
        )
    ]
    report = _import(tmp_path, links)
    inertia = yaml.safe_load(report.out.read_text())["bodies"][0]["inertia"]
    np.testing.assert_allclose(inertia, [0.02, 0.03, 0.04, 0, 0, 0], atol=1e-15)
    assert "parallel-axis" in report.out.read_text()


def test_a_planar_body_with_only_izz_is_completed_without_changing_its_dynamics(tmp_path):
    links = [link(1, "PLANAR_XY", q_initial=[0.1, 0.2, 0.3], inertia=(0, 0, 0.2, 0, 0, 0), com=(0.1, 0, 0))]
    sets = [cable_set("main", four_cables(1, height=0.0))]
    report = _import(tmp_path, links, sets=sets)
    assert yaml.safe_load(report.out.read_text())["bodies"][0]["inertia"][:3] == [0.1, 0.1, 0.2]
    q = np.array([0.1, 0.2, 0.3])
    m, c = 1.0, 0.1  # M of a planar body: mass 1, COM 0.1 from the joint, Izz 0.2
    expected = np.array(
        [
            [m, 0, -m * c * np.sin(q[2])],
            [0, m, m * c * np.cos(q[2])],
            [-m * c * np.sin(q[2]), m * c * np.cos(q[2]), 0.2 + m * c * c],
        ]
    )
    np.testing.assert_allclose(report.robot.mass_matrix(q), expected, atol=1e-14)
    assert "only turns about its z axis" in report.out.read_text()


def test_a_translating_body_with_an_invalid_inertia_gets_zero_inertia(tmp_path):
    report = _import(tmp_path, [link(1, "T_XYZ", inertia=(0, 0, 1, 0, 0, 0))])
    assert yaml.safe_load(report.out.read_text())["bodies"][0]["inertia"] == [0, 0, 0, 0, 0, 0]


@pytest.mark.parametrize(
    ("links", "element", "words"),
    [
        ([link(1, "S_QUATERNION")], "links/link_rigid[1]/joint/@type", "spherical_xyz"),
        ([link(1, "SPATIAL_QUATERNION")], "links/link_rigid[1]/joint/@type", "spatial_xyz"),
        ([link(1, "R_W")], "links/link_rigid[1]/joint/@type", "unknown CASPR joint type 'R_W'"),
        ([link(2, "R_X")], "links/link_rigid[1]/@num", "numbered 1, 2"),
        ([link(1), link(2, parent=2)], "links/link_rigid[2]/parent/num", "0..1"),
        ([link(1, mass=-1)], "links/link_rigid[1]/physical/mass", "negative mass"),
        ([link(1, q_initial=[0, 0])], "links/link_rigid[1]/joint/@q_initial", "expected 1 numbers, got 2"),
        ([link(1, q_min=[1], q_max=[0])], "links/link_rigid[1]/joint/@q_min", "exceeds q_max"),
        ([link(1, "R_X", extra='axis="1 0 0"')], "links/link_rigid[1]/joint/@axis", "only R_AXIS and P_AXIS"),
        ([link(1, "R_AXIS")], "links/link_rigid[1]/joint/@axis", "needs its axis"),
        ([link(1, "R_AXIS", extra='axis="0 0 0"')], "links/link_rigid[1]/joint/@axis", "must not be zero"),
        ([link(1, extra='actuated="yes"')], "links/link_rigid[1]/joint/@actuated", "true or false"),
        ([link(1, ref="centre")], "links/link_rigid[1]/physical/inertia/@ref", "ref="),
        ([link(1, q_initial="0.1 pi")], "links/link_rigid[1]/joint/@q_initial", "'pi'"),
        ([link(1, q_initial="nan")], "links/link_rigid[1]/joint/@q_initial", "finite"),
        ([link(1, q_initial="1_0")], "links/link_rigid[1]/joint/@q_initial", "'1_0'"),
        ([link(1, q_initial="inf")], "links/link_rigid[1]/joint/@q_initial", "finite"),
        (
            [link(1, "S_EULER_XYZ", inertia=(0, 0, 0.2, 0, 0, 0))],
            "links/link_rigid[1]/physical/inertia",
            "turns about more than one axis",
        ),
        (
            [link(1, "U_XY", inertia=(0.1, 0.01, 0.01, 0, 0, 0.2))],
            "links/link_rigid[1]/physical/inertia",
            "principal moment",
        ),
        ([], "links", "no links"),
    ],
)
def test_refusals_name_the_bodies_file_and_the_element(tmp_path, links, element, words):
    folder = write_model(tmp_path / "model", links)
    with pytest.raises(CasprImportError) as info:
        import_caspr_folder(folder, tmp_path / "out.yaml")
    assert info.value.file == str(folder / "Toy_bodies.xml")
    assert info.value.field == element
    assert words in info.value.reason
    assert not (tmp_path / "out.yaml").exists()


def test_missing_elements_are_named(tmp_path):
    folder = write_model(tmp_path / "model", [link(1).replace("<mass>1.0</mass>", "")])
    with pytest.raises(CasprImportError, match=r"links/link_rigid\[1\]/physical: missing <mass>"):
        import_caspr_folder(folder, tmp_path / "out.yaml")
    folder = write_model(tmp_path / "model", [link(1).replace("<mass>1.0</mass>", "<mass> </mass>")])
    with pytest.raises(CasprImportError, match=r"physical/mass: empty element"):
        import_caspr_folder(folder, tmp_path / "out.yaml")
