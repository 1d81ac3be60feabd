"""Fixed bodies merge into their hosts: the dynamics, cables and operational space of a model
with a welded tool equal those of the hand-merged model."""

import numpy as np
import pytest
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

import drake_cable as dc
from drake_cable.model.cable_tables import WORLD_POINT
from drake_cable.model.loader import parse_spec
from drake_cable.rotations import rotation_to_rpy, rpy_to_rotation
from tests.model_cases import random_states

TOOL_RPY = [0.4, 0.3, -0.8]
TOOL_AT = np.array([0.3, 0.05, -0.1])
LINK1 = {"name": "link1", "mass": 1.0, "com": [0.1, 0, 0], "inertia": [0.01, 0.02, 0.02, 0, 0, 0]}
TOOL = {
    "name": "tool",
    "mass": 0.5,
    "com": [0.02, 0.01, 0.05],
    "inertia": [0.002, 0.003, 0.004, 0.0001, 0, 0],
}
LINK2 = {"name": "link2", "mass": 0.3, "com": [0, 0.1, 0], "inertia": [0.003, 0.001, 0.003, 0, 0, 0]}


def welded_model():
    return {
        "name": "welded",
        "bodies": [
            dict(LINK1, joint={"type": "universal_xz", "parent": "world", "location": [0, 0, 1]}),
            dict(
                TOOL,
                segment=[[0, 0, 0], [0, 0, 0.2]],
                joint={
                    "type": "fixed",
                    "parent": "link1",
                    "location": TOOL_AT.tolist(),
                    "rotation": {"rpy": TOOL_RPY},
                },
            ),
            dict(LINK2, joint={"type": "revolute_y", "parent": "tool", "location": [0, 0, 0.2]}),
            {
                "name": "stand",
                "mass": 3.0,
                "inertia": [1, 1, 1, 0, 0, 0],
                "joint": {"type": "fixed", "parent": "world", "location": [0, 0, 2]},
            },
        ],
        "cables": [
            {
                "name": "a",
                "f_max": 50,
                "route": [{"body": "stand", "point": [1, 0, 0]}, {"body": "tool", "point": [0, 0.1, 0.1]}],
            },
            {
                "name": "b",
                "f_max": 50,
                "route": [{"world": [-1, 0, 2]}, {"body": "link2", "point": [0, 0.2, 0]}],
            },
            {
                "name": "c",
                "f_max": 50,
                "route": [{"world": [0, 1, 2]}, {"body": "link1", "point": [0.2, 0, 0]}],
            },
        ],
        "operational_space": {"type": "pose", "body": "tool", "offset": [0, 0, 0.1]},
    }


def merged_model():
    """The same robot written by hand: tool merged into link1 (Drake composite inertia)."""
    R = rpy_to_rotation(TOOL_RPY)

    def inertia(body, R=None, p=None):
        R = np.eye(3) if R is None else R
        p = np.zeros(3) if p is None else p
        rot = RotationalInertia(*body["inertia"]).ReExpress(RotationMatrix(R))
        return SpatialInertia.MakeFromCentralInertia(body["mass"], R @ np.array(body["com"]) + p, rot)

    total = inertia(LINK1)
    total += inertia(TOOL, R, TOOL_AT)
    central = total.Shift(total.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    link1 = {
        "name": "link1",
        "mass": total.get_mass(),
        "com": total.get_com().tolist(),
        "inertia": [central[0, 0], central[1, 1], central[2, 2], central[0, 1], central[0, 2], central[1, 2]],
        "segment": [TOOL_AT.tolist(), (TOOL_AT + R @ [0, 0, 0.2]).tolist()],
        "joint": {"type": "universal_xz", "parent": "world", "location": [0, 0, 1]},
    }
    link2 = dict(
        LINK2,
        joint={
            "type": "revolute_y",
            "parent": "link1",
            "location": (TOOL_AT + R @ [0, 0, 0.2]).tolist(),
            "rotation": {"matrix": R.tolist()},
        },
    )
    data = welded_model()
    data["bodies"] = [link1, link2]
    data["cables"][0]["route"] = [
        {"world": [1, 0, 2]},
        {"body": "link1", "point": (TOOL_AT + R @ [0, 0.1, 0.1]).tolist()},
    ]
    data["operational_space"] = {
        "type": "position",
        "body": "link1",
        "offset": (TOOL_AT + R @ [0, 0, 0.1]).tolist(),
    }
    return data


@pytest.fixture(scope="module")
def pair():
    return dc.load_robot(parse_spec(welded_model(), "welded.yaml")), dc.load_robot(
        parse_spec(merged_model(), "merged.yaml")
    )


def test_merged_model_structure(pair):
    welded, merged = pair
    assert welded.coordinate_names == ["link1.Rx", "link1.Rz", "link2.Ry"]
    assert welded.link_segment_bodies == ["link1"]
    assert set(welded.spec.frames) == {"tool", "stand"}
    assert welded.spec.frames["stand"].body == "world"
    assert welded.cable_tables.point_kind[0] == WORLD_POINT  # a point of the stand is a world point
    assert welded.spec.bodies[0].mass == pytest.approx(1.5)


def test_welded_and_hand_merged_models_agree(pair):
    welded, merged = pair
    R_tool = rpy_to_rotation(TOOL_RPY)
    for q, v in random_states(welded, seed=21):
        a, b = welded.tick_terms(q, v), merged.tick_terms(q, v)
        for name in ("M", "C", "G", "lengths", "L", "link_segments"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=1e-12, err_msg=name)
        np.testing.assert_allclose(a.x[:3], b.x, atol=1e-12)
        np.testing.assert_allclose(a.J[:3], b.J, atol=1e-12)
        R_link1 = merged.joint_kinematics(q)[0][merged.kinematic_tree.joint_of("link1")]
        np.testing.assert_allclose(a.R, R_link1 @ R_tool, atol=1e-12)
        np.testing.assert_allclose(a.x[3:], rotation_to_rpy(R_link1 @ R_tool), atol=1e-12)
        np.testing.assert_allclose(welded.operational_coordinates(q), a.x, atol=1e-12)


def test_segment_of_a_fixed_body_moves_to_a_host_without_one():
    data = welded_model()
    data["bodies"][0]["segment"] = [[0, 0, 0], [0.1, 0, 0]]
    with pytest.raises(
        dc.ModelError,
        match=r"bodies\[1\].segment: body 'tool' is fixed to 'link1', which already has a segment",
    ):
        parse_spec(data, "bad.yaml")
    data = welded_model()
    data["bodies"][3]["segment"] = [[0, 0, 0], [0.1, 0, 0]]
    with pytest.raises(dc.ModelError, match=r"bodies\[3\].segment: body 'stand' is fixed to the world"):
        parse_spec(data, "bad.yaml")
