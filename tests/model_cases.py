"""Small test models built in code: every joint type, rotated joint frames, arbitrary axes, every
attachment type and every operational-space type; and the comparisons of the compiled
kinematics with Drake's plant and with central finite differences that the model tests share."""

from __future__ import annotations

import copy

import numpy as np

from drake_cable.model.joint_types import JOINT_TYPES, dofs

#: A rotated joint frame (roll-pitch-yaw, rad) and an arbitrary axis used throughout.
RPY = [0.3, -0.5, 1.1]
AXIS = [0.3, -0.7, 0.5]
SAMPLES = 20


def joint(jtype: str, parent: str, location, *, rotated: bool, actuated: bool = False) -> dict:
    data = {"type": jtype, "parent": parent, "location": list(location)}
    if rotated:
        data["rotation"] = {"rpy": RPY}
    if jtype in ("revolute", "prismatic"):
        data["axis"] = AXIS
    if actuated:
        data["actuated"] = True
    return data


def two_body_model(jtype: str, *, rotated: bool = True, operational_space: dict | None = None) -> dict:
    """``base`` on the joint under test (from the world), ``tip`` on an arbitrary-axis revolute
    joint in a rotated frame on ``base``; cables of every attachment kind."""
    return {
        "name": f"case_{jtype}",
        "bodies": [
            {
                "name": "base",
                "mass": 1.3,
                "com": [0.05, -0.02, 0.1],
                "inertia": [0.02, 0.03, 0.025, 0.001, -0.002, 0.0015],
                "segment": [[0, 0, 0], [0.2, 0.1, 0.3]],
                "joint": joint(jtype, "world", [0.1, -0.2, 0.4], rotated=rotated),
            },
            {
                "name": "tip",
                "mass": 0.7,
                "com": [0.1, 0.05, -0.03],
                "inertia": [0.004, 0.006, 0.005, 0.0, 0.0005, 0.0],
                "segment": [[0, 0, 0], [0.25, 0, 0]],
                "joint": {
                    "type": "revolute",
                    "parent": "base",
                    "location": [0.2, 0.1, 0.3],
                    "rotation": {"rpy": [-0.4, 0.2, 0.7]},
                    "axis": [1.0, 2.0, -0.5],
                },
            },
        ],
        "cables": [
            {
                "name": "direct",
                "f_max": 100,
                "route": [{"world": [1.5, 1.2, 2.0]}, {"body": "base", "point": [0.1, 0.0, 0.2]}],
            },
            {
                "name": "routed",
                "f_max": 100,
                "route": [
                    {"world": [-1.5, 1.0, 2.2]},
                    {"body": "base", "point": [-0.05, 0.1, 0.25]},
                    {"body": "tip", "point": [0.1, 0.02, 0.0]},
                    {"body": "tip", "point": [0.25, -0.03, 0.01]},
                    {"world": [0.5, -1.8, -1.0]},
                ],
            },
            {
                "name": "swivel",
                "f_max": 100,
                "route": [
                    {"pulley": {"point": [2.0, -2.0, 2.5], "axis": [0, 0, 1], "radius": 0.05}},
                    {"body": "tip", "point": [0.2, 0.0, 0.02]},
                ],
            },
        ],
        "operational_space": operational_space
        or {"type": "pose", "body": "tip", "offset": [0.25, 0.01, -0.02]},
    }


OPERATIONAL_SPACES = {
    "position": {"type": "position", "body": "tip", "offset": [0.25, 0.0, 0.01]},
    "position_xz": {"type": "position", "body": "tip", "offset": [0.25, 0.0, 0.01], "axes": "xz"},
    "pose": {"type": "pose", "body": "tip", "offset": [0.25, 0.01, -0.02]},
    "pose_subset": {
        "type": "pose",
        "body": "tip",
        "offset": [0.25, 0.01, -0.02],
        "axes": "yz",
        "angles": ["roll", "yaw"],
    },
    "orientation": {"type": "orientation", "body": "tip"},
    "orientation_pitch": {"type": "orientation", "body": "base", "angles": ["pitch"]},
    "points": {
        "type": "points",
        "points": [
            {"body": "tip", "offset": [0.25, 0, 0]},
            {"body": "base", "offset": [0.1, 0.1, 0.0], "axes": "xy"},
            {"body": "tip", "offset": [0, 0.1, 0.0], "axes": "z"},
        ],
    },
}


def all_joint_cases() -> dict[str, dict]:
    """One two-body model per joint type (rotated frames), plus unrotated variants."""
    cases = {f"{t}_rotated": two_body_model(t, rotated=True) for t in JOINT_TYPES}
    for t in ("revolute", "prismatic", "spherical_fixed_xyz", "universal_xz", "planar_yz"):
        cases[f"{t}_plain"] = two_body_model(t, rotated=False)
    return cases


def random_states(robot, seed: int, count: int = SAMPLES):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield robot.q_initial + rng.uniform(-1.0, 1.0, robot.n), rng.uniform(-1.0, 1.0, robot.n)


def angular_velocity_fd(R_of, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """(3, n) world angular velocity columns of R(q) by central differences of R."""
    R = R_of(q)
    cols = []
    for e in np.eye(len(q)):
        dR = (R_of(q + h * e) - R_of(q - h * e)) / (2 * h)
        W = dR @ R.T
        cols.append([W[2, 1], W[0, 2], W[1, 0]])
    return np.array(cols).T


def body_poses_from_plant(robot, q) -> dict[str, np.ndarray]:
    robot.set_state(q)
    return {
        name: robot.info.bodies[name].EvalPoseInWorld(robot.context).GetAsMatrix34()
        for name in robot.kinematic_tree.body_names
    }


def mutated(model: dict, path, value) -> dict:
    data = copy.deepcopy(model)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def dof_count(jtype: str) -> int:
    return dofs(jtype)


def straight_arm() -> dict:
    """Two motor-driven links straight along x (no cables): at q = 0 the tip cannot move along x."""
    link = {
        "mass": 0.5,
        "com": [0.1, 0, 0],
        "inertia": [1e-4, 2e-3, 2e-3, 0, 0, 0],
        "segment": [[0, 0, 0], [0.2, 0, 0]],
    }
    return {
        "name": "straight_arm",
        "bodies": [
            {
                **link,
                "name": "a",
                "joint": {"type": "universal_yz", "parent": "world", "location": [0, 0, 0], "actuated": True},
            },
            {
                **link,
                "name": "b",
                "joint": {"type": "universal_yz", "parent": "a", "location": [0.2, 0, 0], "actuated": True},
            },
        ],
        "cables": [],
        "operational_space": {"type": "position", "body": "b", "offset": [0.2, 0, 0]},
    }
