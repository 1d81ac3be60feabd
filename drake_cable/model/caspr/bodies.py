"""CASPR's ``*_bodies.xml`` (``<links>`` of ``<link_rigid>``) → the model format's ``bodies``.

Per link (``links/link_rigid[k]``, numbered 1..N in file order, each parent numbered lower):

* ``<joint type=...>`` → ``joint.type`` by :data:`CASPR_JOINT_TYPES` (the quaternion types are
  refused with the alternative, :func:`~drake_cable.model.joint_types.refusal`); ``axis``
  (``R_AXIS``, ``P_AXIS``) → ``joint.axis``; ``q_initial``, ``q_min``, ``q_max`` → the same
  fields (empty: CASPR's defaults, 0 and ±π per rotation, ±∞ per translation);
  ``actuated="true"`` → ``actuated: true`` with unbounded efforts (CASPR stores none);
* ``<parent><num>`` → ``joint.parent`` (0 is the world), ``<parent><location>`` →
  ``joint.location`` (parent frame, no rotation: CASPR's joint frames keep the parent's axes);
* ``<physical>``: ``mass``, ``com_location`` → ``com``, ``<inertia ref="com">`` → ``inertia``
  (``ref="joint"``: moved to the COM by the parallel-axis theorem, as CASPR does), and
  ``end_location`` → ``segment: [[0, 0, 0], end_location]`` (CASPR's interference line).

An inertia Drake rejects is completed when the body can only ever turn about one of its axes
(all rotations on its chain share that axis, as in a planar model that gives only Izz): the
other two moments do not enter M, C or G, so they are set to half the given one (valid, and
the dynamics are unchanged); otherwise it is refused. Nothing here touches Drake.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_cable.model.caspr.names import renamed, unique_identifiers
from drake_cable.model.caspr.xml_node import XmlNode
from drake_cable.model.inertia import inertia_problem
from drake_cable.model.joint_types import JOINT_TYPES, refusal

#: CASPR joint type → the model format's type (same coordinates, same order, v = q̇).
CASPR_JOINT_TYPES = {
    "R_X": "revolute_x",
    "R_Y": "revolute_y",
    "R_Z": "revolute_z",
    "R_AXIS": "revolute",
    "P_X": "prismatic_x",
    "P_AXIS": "prismatic",
    "P_XY": "prismatic_xy",
    "P_XZ": "prismatic_xz",
    "T_XYZ": "prismatic_xyz",
    "U_XY": "universal_xy",
    "U_XZ": "universal_xz",
    "U_YZ": "universal_yz",
    "S_EULER_XYZ": "spherical_xyz",
    "S_FIXED_XYZ": "spherical_fixed_xyz",
    "SPATIAL_EULER_XYZ": "spatial_xyz",
    "PLANAR_XY": "planar_xy",
    "PLANAR_XZ": "planar_xz",
    "PLANAR_YZ": "planar_yz",
}
_AXIS_TYPES = ("R_AXIS", "P_AXIS")
_UNIT = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}


@dataclass
class Links:
    """The imported bodies and what the importer needs to know about CASPR's links.

    Attributes:
        bodies: the ``bodies`` entries (plain dicts of the model format), link order.
        paths: ``links/link_rigid[k]`` of each body.
        display_names: CASPR's ``name`` of each link.
        coms: (3,) centre of mass of each link from its joint point [m] (for ``com`` attachments).
        end_locations: (3,) CASPR's ``end_location`` of each link [m].
        choices: what the importer decided, one sentence each.
    """

    bodies: list[dict] = field(default_factory=list)
    paths: list[str] = field(default_factory=list)
    display_names: list[str] = field(default_factory=list)
    coms: list[np.ndarray] = field(default_factory=list)
    end_locations: list[np.ndarray] = field(default_factory=list)
    choices: list[str] = field(default_factory=list)

    def name_of(self, link_num: int) -> str:
        """The body name of CASPR link ``link_num`` (1-based)."""
        return self.bodies[link_num - 1]["name"]


def _rotation_axes(format_type: str, axis: np.ndarray | None) -> list[np.ndarray]:
    """The unit rotation axes (joint frame) of a joint's rotational coordinates."""
    return [
        axis if letter is None else _UNIT[letter]
        for kind, letter, _ in JOINT_TYPES[format_type]
        if kind == "R"
    ]


def _default_limits(format_type: str) -> tuple[list[float], list[float]]:
    """CASPR's default user limits: ±π per rotation, ±∞ per translation (coordinate order)."""
    stack = sorted(JOINT_TYPES[format_type], key=lambda s: s[2])
    bound = [np.pi if kind == "R" else np.inf for kind, _, _ in stack]
    return [-b for b in bound], bound


def _read_joint(node: XmlNode, link_path: str, choices: list[str]) -> tuple[dict, list[np.ndarray]]:
    caspr_type = node.attribute("type")
    if caspr_type not in CASPR_JOINT_TYPES:
        why = refusal(caspr_type)
        if why is not None:
            node.fail(f"CASPR joint type {caspr_type}: {why}", "type")
        node.fail(f"unknown CASPR joint type {caspr_type!r} (known: {', '.join(CASPR_JOINT_TYPES)})", "type")
    jtype = CASPR_JOINT_TYPES[caspr_type]
    n = len(JOINT_TYPES[jtype])
    joint: dict = {"type": jtype}
    axis = None
    if caspr_type in _AXIS_TYPES:
        given = node.attribute_vector("axis", 3)
        if given is None:
            node.fail(f"a {caspr_type} joint needs its axis", "axis")
        if not np.linalg.norm(given) > 0.0:
            node.fail("the joint axis must not be zero", "axis")
        joint["axis"] = given.tolist()  # as given; the format normalises it, as CASPR does
        axis = given / np.linalg.norm(given)
    elif node.has("axis"):
        node.fail(f"only R_AXIS and P_AXIS joints take an axis ({caspr_type} has fixed axes)", "axis")
    q_initial = node.attribute_vector("q_initial", n)
    if q_initial is None:
        q_initial = np.zeros(n)
        choices.append(f"{link_path}: no q_initial, CASPR's default 0 used")
    low, high = _default_limits(jtype)
    q_min = node.attribute_vector("q_min", n, allow_inf=True)
    q_max = node.attribute_vector("q_max", n, allow_inf=True)
    if q_min is None or q_max is None:
        choices.append(
            f"{link_path}: missing q_min/q_max, CASPR's defaults (±π rotations, ±∞ translations) used"
        )
    q_min = np.array(low) if q_min is None else q_min
    q_max = np.array(high) if q_max is None else q_max
    if np.any(q_min > q_max):
        node.fail(f"q_min {q_min.tolist()} exceeds q_max {q_max.tolist()}", "q_min")
    actuated = node.attribute("actuated", "false")
    if actuated not in ("true", "false"):
        node.fail(f"expected true or false, got {actuated!r}", "actuated")
    joint.update(q_initial=q_initial.tolist(), q_min=q_min.tolist(), q_max=q_max.tolist())
    if actuated == "true":
        joint["actuated"] = True
    return joint, _rotation_axes(jtype, axis)


def _read_inertia(
    node: XmlNode, mass: float, com: np.ndarray, link_path: str, choices: list[str]
) -> np.ndarray:
    """The central inertia (3×3, body axes [kg m²]) of ``<inertia ref=...>``."""
    ref = node.attribute("ref")
    if ref not in ("com", "joint"):
        node.fail(f'expected ref="com" or ref="joint", got {ref!r}', "ref")
    ixx, iyy, izz, ixy, ixz, iyz = (node.child_number(t) for t in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"))
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if ref == "joint":
        inertia = inertia - mass * (float(com @ com) * np.eye(3) - np.outer(com, com))
        choices.append(
            f"{link_path}: inertia given about the joint, moved to the COM (parallel-axis theorem)"
        )
    return inertia


def _complete_inertia(
    node: XmlNode,
    mass: float,
    inertia: np.ndarray,
    chain_axes: list[np.ndarray],
    link_path: str,
    choices: list[str],
) -> np.ndarray:
    """``inertia`` if Drake accepts it, else the completion described in the module docstring."""
    problem = inertia_problem(mass, inertia)
    if problem is None:
        return inertia
    given = "(Ixx, Iyy, Izz) = " + ", ".join(f"{v:g}" for v in np.diag(inertia))
    if not chain_axes:  # the body never turns: its inertia enters nothing
        choices.append(
            f"{link_path}: inertia {given} is not valid for Drake; the body only translates, so it is set to 0"
        )
        return np.zeros((3, 3))
    a = chain_axes[0]
    shared = all(abs(abs(float(a @ b)) - 1.0) < 1e-12 for b in chain_axes)
    axis = next((k for k, u in enumerate(np.eye(3)) if abs(abs(float(a @ u)) - 1.0) < 1e-12), None)
    if shared and axis is not None:
        others = [k for k in range(3) if k != axis]
        if all(inertia[axis, k] == 0.0 for k in others):
            moment = float(inertia[axis, axis])
            completed = np.diag([moment / 2.0] * 3)
            completed[axis, axis] = moment
            a_, b_, c_ = ("xyz"[k] * 2 for k in (others[0], others[1], axis))
            choices.append(
                f"{link_path}: inertia {given} is not valid for Drake; the body only turns about its "
                f"{'xyz'[axis]} axis, so I{a_} = I{b_} = I{c_}/2 = {moment / 2.0:g} kg m^2 (M, C, G unchanged)"
            )
            return completed
    node.fail(
        f"{problem}; the body turns about more than one axis (or about one with products of inertia), "
        "so the missing moments matter: give a physically valid inertia"
    )


def read_links(root: XmlNode) -> Links:
    """All links of a bodies file (root ``<bodies_system>``) as model-format bodies."""
    links_node = root.child("links")
    items = links_node.children()
    if not items:
        links_node.fail("no links")
    out = Links()
    chain_axes: list[list[np.ndarray]] = []
    parents: list[int] = []
    raw = []
    for k, node in enumerate(items, start=1):
        if node.tag != "link_rigid":
            node.fail(f"unknown link type <{node.tag}> (CASPR has only <link_rigid>)")
        num = node.attribute("num")
        if num != str(k):
            node.fail(f"links must be numbered 1, 2, ... in file order: this is link {k}, num={num!r}", "num")
        joint, axes = _read_joint(node.child("joint"), node.path, out.choices)
        parent = node.child("parent")
        parent_num_text = parent.child("num").text()
        if not parent_num_text.isdigit() or int(parent_num_text) >= k:
            parent.child("num").fail(
                f"the parent of link {k} must be a link numbered 0..{k - 1}, got {parent_num_text!r}"
            )
        parent_num = int(parent_num_text)
        physical = node.child("physical")
        mass = physical.child_number("mass")
        if mass < 0.0:
            physical.child("mass").fail(f"negative mass {mass}")
        com = physical.child_vector("com_location")
        end = physical.child_vector("end_location")
        inertia = _read_inertia(physical.child("inertia"), mass, com, node.path, out.choices)
        chain_axes.append(axes + (chain_axes[parent_num - 1] if parent_num else []))
        inertia = _complete_inertia(
            physical.child("inertia"), mass, inertia, chain_axes[-1], node.path, out.choices
        )
        parents.append(parent_num)
        raw.append((node, joint, parent.child_vector("location"), mass, com, inertia, end))
        out.display_names.append(node.attribute("name", ""))
    names = unique_identifiers(out.display_names, [f"link_{k}" for k in range(1, len(items) + 1)])
    for (node, joint, location, mass, com, inertia, end), parent_num, name in zip(raw, parents, names):
        joint = {
            "type": joint["type"],
            "parent": "world" if parent_num == 0 else names[parent_num - 1],
            "location": location.tolist(),
            **{k: v for k, v in joint.items() if k != "type"},
        }
        out.bodies.append(
            {
                "name": name,
                "mass": mass,
                "com": com.tolist(),
                "inertia": [
                    inertia[0, 0],
                    inertia[1, 1],
                    inertia[2, 2],
                    inertia[0, 1],
                    inertia[0, 2],
                    inertia[1, 2],
                ],
                "segment": [[0.0, 0.0, 0.0], end.tolist()],
                "joint": joint,
            }
        )
        out.paths.append(node.path)
        out.coms.append(com)
        out.end_locations.append(end)
    changes = renamed(out.display_names, names)
    if changes:
        out.choices.append(f"link names made identifiers: {', '.join(changes)}")
    if any(b["joint"].get("actuated") for b in out.bodies):
        out.choices.append("actuated joints: efforts unbounded (CASPR's XML stores no effort limits)")
    out.choices.append("each body's segment (interference line) is joint point → CASPR's end_location")
    return out
