"""CASPR cable sets → cables: ideal cables, joint- and com-referenced attachments, swivel
pulleys, multi-segment routes, tension bounds, set choice, and the refusals."""

import numpy as np
import pytest
import yaml

from drake_cable.model.caspr import CasprImportError, import_caspr_folder
from tests.caspr_fixtures import cable, cable_set, four_cables, link, point, pulley, write_model

COM = (0.0, 0.1, 0.02)


def _import(tmp_path, sets, links=None, **kwargs):
    links = links or [link(1, "S_EULER_XYZ", q_initial=[0.1, -0.1, 0.2], com=COM)]
    folder = write_model(tmp_path / "model", links, sets, **kwargs)
    return import_caspr_folder(
        folder, tmp_path / "out.yaml", **{k: v for k, v in kwargs.items() if k == "cable_set"}
    )


def _cables(report):
    return yaml.safe_load(report.out.read_text())["cables"]


def test_joint_and_com_references_give_the_same_cable(tmp_path):
    loc = (0.05, 0.2, -0.03)
    com_relative = tuple(np.subtract(loc, COM))
    joint = four_cables() + [cable("by joint", [point(0, (1, 1, 1)), point(1, loc)], ref="joint")]
    com = four_cables() + [cable("by com", [point(0, (1, 1, 1)), point(1, com_relative)], ref="com")]
    a = _import(tmp_path / "a", [cable_set("main", joint)])
    b = _import(tmp_path / "b", [cable_set("main", com)])
    q = a.robot.q_initial
    np.testing.assert_allclose(b.robot.cable_lengths(q), a.robot.cable_lengths(q), atol=1e-15)
    np.testing.assert_allclose(b.robot.cable_jacobian(q), a.robot.cable_jacobian(q), atol=1e-15)
    assert _cables(b)[4]["route"] == [
        {"world": [1, 1, 1]},
        {"body": "link_1", "point": list(np.add(COM, com_relative))},
    ]
    assert 'attachment_reference="com"' in b.out.read_text()


def test_a_world_point_is_the_same_with_either_reference(tmp_path):
    cables = four_cables() + [cable("c", [point(0, (1, 2, 3)), point(1, (0, 0.2, 0))], ref="com")]
    assert _cables(_import(tmp_path, [cable_set("main", cables)]))[4]["route"][0] == {"world": [1, 2, 3]}


def test_ideal_cable_fields(tmp_path):
    cables = four_cables()[:3] + [
        cable(
            "Cable #4",
            [point(0, (0.5, 0, 0.3)), point(1, (0, 0.1, 0)), point(1, (0, 0.2, 0))],
            f_min="0.5",
            f_max="80",
        )
    ]
    report = _import(tmp_path, [cable_set("main", cables)])
    last = _cables(report)[3]
    assert last == {
        "name": "cable_4",
        "f_min": 0.5,
        "f_max": 80,
        "route": [
            {"world": [0.5, 0, 0.3]},
            {"body": "link_1", "point": [0, 0.1, 0]},
            {"body": "link_1", "point": [0, 0.2, 0]},
        ],
    }
    np.testing.assert_array_equal(report.robot.actuation_bounds()[0], [1, 1, 1, 0.5])


def test_a_base_rotating_pulley_becomes_a_swivel_pulley(tmp_path):
    cables = four_cables()[:3] + [cable("p", [pulley((1, 0, 1), (0, 0, 2), 0.05), point(1, (0, 0.2, 0))])]
    report = _import(tmp_path, [cable_set("main", cables)])
    assert _cables(report)[3]["route"][0] == {
        "pulley": {"point": [1, 0, 1], "axis": [0, 0, 2], "radius": 0.05}
    }
    # the length counts the wrapped arc from the entry point, unlike a straight cable from it
    straight = _import(
        tmp_path / "s",
        [cable_set("main", four_cables()[:3] + [cable("s", [point(0, (1, 0, 1)), point(1, (0, 0.2, 0))])])],
    )
    q = report.robot.q_initial
    assert abs(report.robot.cable_lengths(q)[3] - straight.robot.cable_lengths(q)[3]) > 1e-3


def test_missing_bounds_take_defaults_and_the_diameter_is_ignored(tmp_path):
    cables = four_cables()[:3] + [
        cable("c", [point(0, (0.5, 0, 0.3)), point(1, (0, 0.1, 0))], properties="<diameter>0.002</diameter>")
    ]
    report = _import(tmp_path, [cable_set("main", cables)])
    assert _cables(report)[3]["f_min"] == 0 and _cables(report)[3]["f_max"] == np.inf
    text = report.out.read_text()
    assert (
        "no <force_min>, 0 N used" in text
        and "no <force_max>, inf N used" in text
        and "<diameter> ignored" in text
    )


def test_the_cable_set_is_the_default_or_the_one_asked_for(tmp_path):
    sets = [cable_set("main", four_cables()), cable_set("other", four_cables()[:3])]
    assert _import(tmp_path / "a", sets).robot.m == 4
    folder = write_model(tmp_path / "b", [link(1, "S_EULER_XYZ")], sets)
    report = import_caspr_folder(folder, tmp_path / "b.yaml", cable_set="other")
    assert report.robot.m == 3 and report.cable_set == "other"
    assert "cable set 'other' chosen with --cable-set" in report.out.read_text()
    single = _import(tmp_path / "c", [cable_set("only", four_cables())], default_cable_set=None)
    assert single.cable_set == "only" and "names no default_cable_set" in single.out.read_text()


VSD = cable("v", [point(0, (1, 0, 0)), point(1, (0, 0.2, 0))], tag="cable_vsd_polynomial")
SPRING = cable("s", [point(0, (1, 0, 0)), point(1, (0, 0.2, 0))], tag="cable_passive_linear_spring")
SCREW = (
    "<screw_base_rotating_pulley><constant_winch_point>1 0 0</constant_winch_point>"
    "<winch_vector>0 1 0</winch_vector></screw_base_rotating_pulley>"
)


@pytest.mark.parametrize(
    ("sets", "default", "element", "words"),
    [
        (
            [cable_set("main", four_cables()[:3] + [VSD]), cable_set("ideal", four_cables())],
            "main",
            "cable_set[@id='main']/cable_vsd_polynomial[1]",
            "variable-stiffness cable (polynomial force-deformation), not an ideal cable: the model format has only ideal cables; cable sets of this file that import: ideal (--cable-set)",
        ),
        (
            [cable_set("main", [SPRING])],
            "main",
            "cable_set[@id='main']/cable_passive_linear_spring[1]",
            "no cable set of this file imports",
        ),
        (
            [cable_set("main", [cable("w", [SCREW, point(1, (0, 0.2, 0))])])],
            "main",
            "cable_set[@id='main']/cable_ideal[1]/attachments/screw_base_rotating_pulley[1]",
            "travels along the drum",
        ),
        (
            [cable_set("main", [cable("w", ["<tie/>", point(1, (0, 0.2, 0))])])],
            "main",
            "cable_set[@id='main']/cable_ideal[1]/attachments/tie[1]",
            "unknown attachment",
        ),
        (
            [cable_set("main", ["<cable_elastic name='e'/>"])],
            "main",
            "cable_set[@id='main']/cable_elastic[1]",
            "unknown cable type",
        ),
        (
            [cable_set("main", four_cables())],
            "gone",
            "cables/@default_cable_set",
            "'gone' is not in the file (sets: main)",
        ),
        (
            [cable_set("a", four_cables()), cable_set("b", four_cables())],
            None,
            "cables/@default_cable_set",
            "choose one with --cable-set (sets: a, b)",
        ),
        (
            [cable_set("main", []), cable_set("main", [])],
            "main",
            "cable_set[2]/@id",
            "duplicate cable set id 'main'",
        ),
        (
            [cable_set("main", [cable("c", [point(0, (1, 0, 0)), pulley((1, 0, 1), (0, 0, 1), 0.05)])])],
            "main",
            "cable_set[@id='main']/cable_ideal[1]/attachments/base_rotating_pulley[1]",
            "first attachment",
        ),
        (
            [cable_set("main", [cable("c", [pulley((1, 0, 1), (0, 0, 1), 0.05), point(0, (0, 0, 0))])])],
            "main",
            "cable_set[@id='main']/cable_ideal[1]/attachments/attachment[1]",
            "moving link",
        ),
        (
            [cable_set("main", [cable("c", [pulley((1, 0, 1), (0, 0, 1), -1), point(1, (0, 0, 0))])])],
            "main",
            "base_rotating_pulley[1]/pulley_radius",
            "positive",
        ),
        (
            [cable_set("main", [cable("c", [point(0, (1, 0, 0)), point(2, (0, 0, 0))])])],
            "main",
            "attachments/attachment[2]/link",
            "0..1",
        ),
        (
            [cable_set("main", [cable("c", [point(0, (1, 0, 0))])])],
            "main",
            "cable_ideal[1]/attachments",
            "at least 2 attachments",
        ),
        (
            [cable_set("main", [cable("c", [point(0, (1, 0, 0)), point(1, (0, 0, 0))], f_min="-1")])],
            "main",
            "properties/force_min",
            "only pull",
        ),
        (
            [
                cable_set(
                    "main", [cable("c", [point(0, (1, 0, 0)), point(1, (0, 0, 0))], f_min="5", f_max="2")]
                )
            ],
            "main",
            "properties/force_min",
            "exceeds force_max",
        ),
        (
            [cable_set("main", [cable("c", [point(0, (1, 0, 0)), point(1, (0, 0, 0))], ref="tip")])],
            "main",
            "cable_ideal[1]/@attachment_reference",
            '"joint" or "com"',
        ),
        (
            [cable_set("main", [cable("c", [point(0, (1, 0, 0)), point(1, (0, 0, 0))], f_max="lots")])],
            "main",
            "properties/force_max",
            "'lots'",
        ),
    ],
)
def test_refusals_name_the_cables_file_and_the_element(tmp_path, sets, default, element, words):
    folder = write_model(tmp_path / "model", [link(1, "S_EULER_XYZ")], sets, default_cable_set=default)
    with pytest.raises(CasprImportError) as info:
        import_caspr_folder(folder, tmp_path / "out.yaml")
    assert info.value.file == str(folder / "Toy_cables.xml")
    assert info.value.field.endswith(element), info.value.field
    assert words in info.value.reason


def test_an_unknown_requested_set_lists_the_sets(tmp_path):
    folder = write_model(tmp_path / "model", [link(1, "S_EULER_XYZ")])
    with pytest.raises(CasprImportError, match=r"cables: no cable set 'x' \(sets: main\)"):
        import_caspr_folder(folder, tmp_path / "out.yaml", cable_set="x")


def test_geometry_faults_found_by_the_loader_name_the_cable_element(tmp_path):
    same = four_cables()[:3] + [cable("zero", [point(1, (0, 0.2, 0)), point(1, (0, 0.2, 0))])]
    folder = write_model(tmp_path / "model", [link(1, "S_EULER_XYZ")], [cable_set("main", same)])
    with pytest.raises(CasprImportError) as info:
        import_caspr_folder(folder, tmp_path / "out.yaml")
    assert info.value.file == str(folder / "Toy_cables.xml")
    assert info.value.field == "cable_set[@id='main']/cable_ideal[4]"
    assert "zero-length segment" in info.value.reason and "[imported model: cables[3]" in info.value.reason
