"""CASPR operational sets → the operational space: position, pose_euler_xyz (with
active_axes subsets), orientation_euler_xyz, several points, the set choice, the importer's
rule for models that define none, and the refusals."""

import numpy as np
import pytest
import yaml

from drake_cable.model.caspr import CasprImportError, import_caspr_folder
from tests.caspr_fixtures import cable_set, four_cables, link, op_set, position, write_model

ARM = [
    link(1, "S_EULER_XYZ", q_initial=[0.1, 0.2, 0.3], q_min=[-1] * 3, q_max=[1] * 3, end=(0, 0.3, 0)),
    link(2, "R_X", parent=1, location=(0, 0.3, 0), q_initial=[-0.3], q_min=[-1], q_max=[1], end=(0, 0.25, 0)),
]
ARM_CABLES = [cable_set("main", four_cables(1) + four_cables(2))]


def _import(tmp_path, op_sets, default="op", links=ARM, sets=ARM_CABLES, op_set=None, **kwargs):
    folder = write_model(tmp_path / "model", links, sets, op_sets, default_op_set=default, **kwargs)
    return import_caspr_folder(folder, tmp_path / "out.yaml", op_set=op_set)


def _space(report):
    return yaml.safe_load(report.out.read_text())["operational_space"]


@pytest.mark.parametrize(
    ("element", "expected", "r"),
    [
        (
            position(2, (0, 0.25, 0), "xz"),
            {"type": "position", "body": "link_2", "offset": [0, 0.25, 0], "axes": "xz"},
            2,
        ),
        (
            position(2, (0, 0.25, 0), "xyzabg", "pose_euler_xyz"),
            {
                "type": "pose",
                "body": "link_2",
                "offset": [0, 0.25, 0],
                "axes": "xyz",
                "angles": ["roll", "pitch", "yaw"],
            },
            6,
        ),
        (
            position(2, (0, 0.25, 0), "xyzag", "pose_euler_xyz"),
            {
                "type": "pose",
                "body": "link_2",
                "offset": [0, 0.25, 0],
                "axes": "xyz",
                "angles": ["roll", "yaw"],
            },
            5,
        ),
        (
            position(2, (0, 0.25, 0), "ag", "pose_euler_xyz"),
            {"type": "orientation", "body": "link_2", "angles": ["roll", "yaw"]},
            2,
        ),
        (
            position(2, (0, 0.25, 0), "yz", "pose_euler_xyz"),
            {"type": "position", "body": "link_2", "offset": [0, 0.25, 0], "axes": "yz"},
            2,
        ),
        (
            position(1, axes="abg", tag="orientation_euler_xyz"),
            {"type": "orientation", "body": "link_1", "angles": ["roll", "pitch", "yaw"]},
            3,
        ),
    ],
)
def test_each_operational_space_type(tmp_path, element, expected, r):
    report = _import(tmp_path, [op_set("op", [element])])
    assert _space(report) == expected
    assert report.robot.r == r and report.operational_set == "op"


def test_pose_angles_are_caspr_pose_euler_xyz_angles(tmp_path):
    report = _import(tmp_path, [op_set("op", [position(2, (0, 0.25, 0), "xyzabg", "pose_euler_xyz")])])
    robot = report.robot
    tip = robot.operational_coordinates(robot.q_initial)
    # CASPR's extraction: a = atan2(R32, R33), b = atan2(-R31, sqrt(R11^2 + R21^2)), g = atan2(R21, R11)
    a, b, g = 0.1, 0.2, 0.3
    c = lambda t: np.cos(t)  # noqa: E731
    s = lambda t: np.sin(t)  # noqa: E731
    Rx = lambda t: np.array([[1, 0, 0], [0, c(t), -s(t)], [0, s(t), c(t)]])  # noqa: E731
    Ry = lambda t: np.array([[c(t), 0, s(t)], [0, 1, 0], [-s(t), 0, c(t)]])  # noqa: E731
    Rz = lambda t: np.array([[c(t), -s(t), 0], [s(t), c(t), 0], [0, 0, 1]])  # noqa: E731
    R = Rx(a) @ Ry(b) @ Rz(g) @ Rx(-0.3)
    expected = [
        np.arctan2(R[2, 1], R[2, 2]),
        np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])),
        np.arctan2(R[1, 0], R[0, 0]),
    ]
    np.testing.assert_allclose(tip[3:], expected, atol=1e-12)
    np.testing.assert_allclose(
        tip[:3], Rx(a) @ Ry(b) @ Rz(g) @ (np.array([0, 0.3, 0]) + Rx(-0.3) @ [0, 0.25, 0]), atol=1e-12
    )


def test_orientation_euler_xyz_records_the_angle_convention(tmp_path):
    report = _import(tmp_path, [op_set("op", [position(1, axes="ab", tag="orientation_euler_xyz")])])
    assert "CASPR: intrinsic x-y-z" in report.out.read_text()


def test_several_positions_stack_as_points(tmp_path):
    report = _import(
        tmp_path, [op_set("op", [position(1, (0, 0.3, 0), "z"), position(2, (0, 0.25, 0), "xz")])]
    )
    assert _space(report) == {
        "type": "points",
        "points": [
            {"body": "link_1", "offset": [0, 0.3, 0], "axes": "z"},
            {"body": "link_2", "offset": [0, 0.25, 0], "axes": "xz"},
        ],
    }
    assert report.robot.r == 3


def test_axes_out_of_order_are_reordered_and_recorded(tmp_path):
    report = _import(tmp_path, [op_set("op", [position(2, axes="zx")])])
    assert _space(report)["axes"] == "xz"
    assert "active_axes 'zx' reordered to 'xz'" in report.out.read_text()


def test_the_op_set_is_the_default_or_the_one_asked_for(tmp_path):
    sets = [op_set("op", [position(2, axes="x")]), op_set("other", [position(1, (0, 0.3, 0), "yz")])]
    assert _import(tmp_path / "a", sets).robot.r == 1
    report = _import(tmp_path / "b", sets, op_set="other")
    assert report.robot.r == 2 and report.operational_set == "other"
    assert "chosen with --op-set" in report.out.read_text()


def test_without_a_default_the_last_links_end_point_is_used_along_the_axes_it_moves(tmp_path):
    report = _import(tmp_path, [op_set("unused", [position(1)])], default="")
    assert _space(report) == {"type": "position", "body": "link_2", "offset": [0, 0.25, 0], "axes": "xyz"}
    assert report.operational_set == ""
    assert "defines no default operational space" in report.out.read_text()
    assert "sets in the file: unused" in report.out.read_text()
    planar = [link(1, "PLANAR_XZ", q_initial=[0, 0, 0], end=(0.1, 0, 0))]
    sets = [cable_set("main", four_cables(1, height=0.0))]
    assert _space(_import(tmp_path / "planar", [], default=None, links=planar, sets=sets))["axes"] == "xz"
    assert _space(_import(tmp_path / "nofile", [], links=planar, sets=sets, op_file=False))["axes"] == "xz"


def test_a_last_link_that_only_turns_gets_its_orientation(tmp_path):
    ball = [link(1, "S_EULER_XYZ", end=(0, 0, 0))]
    report = _import(tmp_path, [], default="", links=ball, sets=[cable_set("main", four_cables())])
    assert _space(report) == {"type": "orientation", "body": "link_1", "angles": ["roll", "pitch", "yaw"]}


@pytest.mark.parametrize(
    ("op_sets", "default", "element", "words"),
    [
        (
            [op_set("op", [position(0)])],
            "op",
            "operational_set[@id='op']/position[1]/link",
            "link 0, the base, cannot move",
        ),
        ([op_set("op", [position(3)])], "op", "operational_set[@id='op']/position[1]/link", "1..2"),
        (
            [op_set("op", [position(1, axes="xa")])],
            "op",
            "operational_set[@id='op']/position[1]/axes/@active_axes",
            "'xyz'",
        ),
        (
            [op_set("op", [position(1, axes="xx")])],
            "op",
            "operational_set[@id='op']/position[1]/axes/@active_axes",
            "non-repeating",
        ),
        (
            [op_set("op", [position(1, axes="")])],
            "op",
            "operational_set[@id='op']/position[1]/axes/@active_axes",
            "non-empty",
        ),
        (
            [op_set("op", ["<velocity/>"])],
            "op",
            "operational_set[@id='op']/velocity[1]",
            "unknown operational space",
        ),
        ([op_set("op", [])], "op", "operational_set[@id='op']", "empty operational set"),
        (
            [op_set("op", [position(1), position(2, axes="ab", tag="orientation_euler_xyz")])],
            "op",
            "operational_set[@id='op']",
            "all are <position>",
        ),
        (
            [op_set("op", [position(1)])],
            "gone",
            "operational_spaces/@default_operational_set",
            "'gone' is not in the file (sets: op)",
        ),
        (
            [op_set("op", [position(1)]), op_set("op", [position(2)])],
            "op",
            "operational_set[2]/@id",
            "duplicate",
        ),
    ],
)
def test_refusals_name_the_operational_spaces_file_and_the_element(
    tmp_path, op_sets, default, element, words
):
    folder = write_model(tmp_path / "model", ARM, ARM_CABLES, op_sets, default_op_set=default)
    with pytest.raises(CasprImportError) as info:
        import_caspr_folder(folder, tmp_path / "out.yaml")
    assert info.value.file == str(folder / "Toy_operational_spaces.xml")
    assert info.value.field == element
    assert words in info.value.reason


def test_op_set_without_an_operational_spaces_file_is_refused(tmp_path):
    folder = write_model(tmp_path / "model", ARM, ARM_CABLES, op_file=False)
    with pytest.raises(CasprImportError, match="the folder has no \\*_operational_spaces.xml"):
        import_caspr_folder(folder, tmp_path / "out.yaml", op_set="op")
