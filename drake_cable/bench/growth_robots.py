"""Synthetic cable robots for ``bench growth``: a hanging spatial chain of n revolute joints held
by m ideal cables, written as a model file (``models/README.md``) as a user would write one.

**The chain.** n links of length :data:`LINK_LENGTH` hang from the world origin along −z; joint i
(at the top of link i) turns about x for even i (0-based) and about y for odd i, so that the tip
moves in 3-D. Each link is a thin rod of :data:`LINK_MASS` with its centre of mass at mid-length
and a segment along its centre line. The start pose bends every joint by ±:data:`BEND` rad
(signs +, +, −, −, … so the chain is neither straight nor planar): a straight chain is
singular (its tip cannot move along it).

**The cables** come in groups of four, all four attached to the end of one link (its point
[0, 0, −L] in the link frame) from world anchors at that point's start position plus
(R cos φ, R sin φ, ±H), φ = 45° + 90° c + ψ (c = 0..3, the heights alternating +, −, +, −) for
R = :data:`ANCHOR_RADIUS`, H = :data:`ANCHOR_HEIGHT`: the anchors form a tetrahedron around the
point, so four equal tensions put no force on it (the group's prestress) and the group holds
the point's 3-D position with tensions of either sign around that prestress. One group at the end
of every third link from the tip (links n, n−3, …, 1-based) holds the whole chain (each group
fixes the three joints above it); so m ≥ 4⌈n/3⌉. Further groups go to the links round-robin from
the tip (n, n−1, …, 1), each one turned by ψ = 137.5° (the golden angle) × its index on that link
so that no two cables coincide. m must be a multiple of 4.

The operational space is the tip's position (x, y, z). Tensions lie in [:data:`F_MIN`,
:data:`F_MAX`] N. :func:`growth_model` returns the model as a mapping; :func:`write_growth_model`
writes it to a YAML file that :func:`~drake_cable.model.robot.load_robot` and a scenario's
``robot`` field take.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

from drake_cable.errors import DrakeCableError

__all__ = [
    "ANCHOR_HEIGHT",
    "ANCHOR_RADIUS",
    "BEND",
    "F_MAX",
    "F_MIN",
    "LINK_LENGTH",
    "LINK_MASS",
    "growth_model",
    "minimum_cables",
    "write_growth_model",
]

#: Link length [m], mass [kg] (a thin rod), start bend of each joint [rad].
LINK_LENGTH = 0.1
LINK_MASS = 0.1
BEND = 0.15
#: Anchors of a group: radius R and height ±H about the link end's start position [m].
ANCHOR_RADIUS = 0.3
ANCHOR_HEIGHT = 0.15
#: Tension bounds [N].
F_MIN = 1.0
F_MAX = 200.0
_GOLDEN = math.radians(137.50776405)


def minimum_cables(n: int) -> int:
    """The fewest cables that hold a chain of n joints: one group of four per three joints."""
    return 4 * math.ceil(n / 3)


def _start_pose(n: int) -> np.ndarray:
    return np.array([BEND if (i // 2) % 2 == 0 else -BEND for i in range(n)])


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _link_ends(q: np.ndarray) -> list[np.ndarray]:
    """World position of each link's end [m] at q."""
    R, p, ends = np.eye(3), np.zeros(3), []
    for i, qi in enumerate(q):
        R = R @ _rot("x" if i % 2 == 0 else "y", float(qi))
        p = p + R @ np.array([0.0, 0.0, -LINK_LENGTH])
        ends.append(p.copy())
    return ends


def _group_links(n: int, m: int) -> list[int]:
    """The (0-based) link of each group of four cables (module docstring)."""
    holding = list(range(n - 1, -1, -3))
    extra = [n - 1 - (g % n) for g in range(m // 4 - len(holding))]
    return holding + extra


def growth_model(n: int, m: int) -> dict:
    """The model file's mapping of a chain of ``n`` joints held by ``m`` cables (module
    docstring)."""
    if not (isinstance(n, int) and n >= 3):
        raise DrakeCableError(f"growth robot: n must be an integer >= 3 (the tip moves in 3-D), got {n!r}")
    if not (isinstance(m, int) and m % 4 == 0 and m >= minimum_cables(n)):
        raise DrakeCableError(
            f"growth robot: m must be a multiple of 4 of at least {minimum_cables(n)} for n = {n} "
            f"(one group of four cables per three joints), got {m!r}"
        )
    L = LINK_LENGTH
    rod = LINK_MASS * L * L / 12.0
    q0 = _start_pose(n)
    bodies = []
    for i in range(n):
        bodies.append(
            {
                "name": f"link{i + 1}",
                "mass": LINK_MASS,
                "com": [0.0, 0.0, -L / 2],
                "inertia": [rod, rod, 0.0, 0.0, 0.0, 0.0],
                "segment": [[0.0, 0.0, 0.0], [0.0, 0.0, -L]],
                "joint": {
                    "type": "revolute_x" if i % 2 == 0 else "revolute_y",
                    "parent": "world" if i == 0 else f"link{i}",
                    "location": [0.0, 0.0, 0.0 if i == 0 else -L],
                    "q_initial": [float(q0[i])],
                    "q_min": [-1.0],
                    "q_max": [1.0],
                },
            }
        )
    ends = _link_ends(q0)
    cables, on_link = [], {}
    for g, link in enumerate(_group_links(n, m)):
        turn = _GOLDEN * on_link.get(link, 0)
        on_link[link] = on_link.get(link, 0) + 1
        for c in range(4):
            phi = math.pi / 4 + c * math.pi / 2 + turn
            offset = [ANCHOR_RADIUS * math.cos(phi), ANCHOR_RADIUS * math.sin(phi), ANCHOR_HEIGHT * (-1) ** c]
            anchor = [round(float(x + o), 9) for x, o in zip(ends[link], offset)]
            cables.append(
                {
                    "name": f"g{g + 1}c{c + 1}",
                    "f_min": F_MIN,
                    "f_max": F_MAX,
                    "route": [{"world": anchor}, {"body": f"link{link + 1}", "point": [0.0, 0.0, -L]}],
                }
            )
    return {
        "name": f"chain_n{n}_m{m}",
        "description": (
            f"bench growth: a hanging chain of {n} revolute joints (x, y alternating) held by {m} "
            "cables in groups of four (drake_cable.bench.growth_robots)"
        ),
        "bodies": bodies,
        "cables": cables,
        "operational_space": {
            "type": "position",
            "body": f"link{n}",
            "offset": [0.0, 0.0, -L],
            "axes": "xyz",
        },
    }


def write_growth_model(n: int, m: int, folder: str | Path) -> Path:
    """Write :func:`growth_model` (n, m) to ``folder/chain_n{n}_m{m}.yaml``; returns the path."""
    model = growth_model(n, m)
    path = Path(folder) / f"{model['name']}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    header = f"# {model['description']}\n"
    path.write_text(header + yaml.safe_dump(model, sort_keys=False, default_flow_style=None))
    return path
