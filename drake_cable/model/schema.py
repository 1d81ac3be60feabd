"""The validated robot model: frozen dataclasses read from a model file.

A model file is YAML (format documented in ``models/README.md``);
:func:`drake_cable.model.loader.load_spec` reads and validates it into a :class:`RobotSpec`.
Nothing here touches Drake.

Conventions (CASPR's, see ``models/README.md``): SI units; each body has exactly one joint to
its parent; ``location`` and ``rotation`` place the joint frame in the parent's frame and the
body frame is the joint frame moved by the joint; the generalised coordinates are the joints'
variables concatenated in the order the bodies appear in the file.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_cable.model.joint_types import JOINT_TYPES, coordinate_labels, dofs

WORLD = "world"
OPERATIONAL_TYPES = ("position", "pose", "orientation", "points")
#: Orientation coordinates, in order; each one's Jacobian row is the world angular velocity
#: about world x, y, z respectively (see :class:`OperationalSpaceSpec`).
ANGLES = ("roll", "pitch", "yaw")


@dataclass(frozen=True)
class JointSpec:
    """The joint that connects a body to its parent.

    Attributes:
        type: one of :data:`~drake_cable.model.joint_types.JOINT_TYPES` (``fixed`` bodies are
            merged into their parents at load and never reach a :class:`RobotSpec`).
        parent: name of the parent body, or ``"world"``.
        location: joint-frame origin in the parent body frame [m], shape (3,).
        rotation: (3, 3) joint-frame orientation relative to the parent body frame (R_PF).
        axis: (3,) unit axis in the joint frame for ``revolute``/``prismatic``, else None.
        q_initial, q_min, q_max: per-DoF initial value and user limits (rad or m). The limits
            are data for the controller's avoidance terms, never enforced in the dynamics.
        actuated: whether every DoF of the joint is driven directly (hybrid robots).
        effort_min, effort_max: per-DoF effort bounds (N or N·m); ±inf when unbounded.
        name: the joint's own name (a Drake-parsed file's joint name), "" for YAML bodies.
    """

    type: str
    parent: str
    location: np.ndarray
    q_initial: np.ndarray
    q_min: np.ndarray
    q_max: np.ndarray
    actuated: bool
    effort_min: np.ndarray
    effort_max: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    axis: np.ndarray | None = None
    name: str = ""

    @property
    def dofs(self) -> int:
        return dofs(self.type)

    @property
    def rotated(self) -> bool:
        """Whether the joint frame is rotated relative to the parent body frame."""
        return not np.array_equal(self.rotation, np.eye(3))


@dataclass(frozen=True)
class BodySpec:
    """A rigid link.

    Attributes:
        name: unique name (not ``"world"``).
        mass: kg, ≥ 0.
        com: centre of mass from the body origin (the joint point), body axes [m].
        inertia: 3×3 inertia about the centre of mass, body axes [kg·m²].
        segment: optional line segment (2×3, body frame [m]) used for cable-link distances.
        joint: the joint to the parent.
    """

    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    segment: np.ndarray | None
    joint: JointSpec


@dataclass(frozen=True)
class BodyFrame:
    """A named frame fixed in a body: a merged ``fixed`` body or a Drake-parsed frame.

    Attributes:
        body: the body it is fixed in (a :class:`BodySpec` name) or ``"world"``.
        rotation: (3, 3) its orientation in that body's frame.
        location: (3,) its origin in that body's frame [m].
    """

    body: str
    rotation: np.ndarray
    location: np.ndarray


@dataclass(frozen=True)
class Attachment:
    """One point of a cable route.

    ``kind`` is ``"world"`` (``point`` in world), ``"body"`` (``point`` in the frame of
    ``body``, measured from its origin: CASPR's ``attachment_reference="joint"``; a ``"com"``
    location is ``com + location``) or ``"pulley"`` (a base swivel pulley: fixed point
    ``point`` in world, swivel/entry ``axis`` (unit) and ``radius`` [m]; only first in a route).
    """

    kind: str
    point: np.ndarray
    body: str | None = None
    axis: np.ndarray | None = None
    radius: float = 0.0


@dataclass(frozen=True)
class CableSpec:
    """An ideal (massless, inextensible, straight-segment) cable.

    Attributes:
        name: unique name.
        f_min, f_max: tension bounds [N], 0 ≤ f_min ≤ f_max.
        route: attachments from the base end to the distal end; consecutive pairs form
            straight segments.
    """

    name: str
    f_min: float
    f_max: float
    route: tuple[Attachment, ...]


@dataclass(frozen=True)
class OperationalPointSpec:
    """One operational point: the selected world ``axes`` (subset of "xyz", in that order) of
    the point ``offset`` [m] fixed in ``body`` (body frame, from its origin)."""

    body: str
    offset: np.ndarray
    axes: str


@dataclass(frozen=True)
class OperationalSpaceSpec:
    """The operational space x = s2(q): stacked point rows, then orientation rows.

    * ``position``: one point (``body``, ``offset``, ``axes``).
    * ``pose``: that point, then the selected ``angles`` of the body's orientation.
    * ``orientation``: the selected ``angles`` of ``body``'s orientation only.
    * ``points``: several points stacked, each with its own body, offset and axes.

    The angles are roll, pitch, yaw of R_WF = R_WB·``rotation`` (R = Rz(yaw)·Ry(pitch)·Rx(roll),
    Drake's RollPitchYaw and CASPR's ``pose_euler_xyz`` extraction). Their Jacobian rows are
    the **world angular velocity** about world x (roll row), y (pitch), z (yaw), not angle
    rates: a subset of the angles selects a subset of those rows (see
    :mod:`drake_cable.control.tracking` for what its tracking error means).

    Attributes:
        type: one of :data:`OPERATIONAL_TYPES`.
        body, offset, axes: the first point (for ``orientation``: the body, its origin, "").
        angles: the selected orientation coordinates (a sub-tuple of :data:`ANGLES`).
        points: every point (one for ``position``/``pose``, none for ``orientation``).
        rotation: (3, 3) orientation of the oriented frame in ``body`` (identity unless the
            space names a merged fixed body or a parsed frame), or None.
    """

    type: str
    body: str
    offset: np.ndarray
    axes: str
    angles: tuple[str, ...] = ()
    points: tuple[OperationalPointSpec, ...] = ()
    rotation: np.ndarray | None = None

    @property
    def dimension(self) -> int:
        return sum(len(p.axes) for p in self.points) + len(self.angles)


@dataclass(frozen=True)
class RobotSpec:
    """A validated robot model.

    Attributes:
        frames: named frames fixed in bodies (merged ``fixed`` bodies, parsed frames); the
            cables and the operational space were already resolved through them.
    """

    name: str
    description: str
    bodies: tuple[BodySpec, ...]
    cables: tuple[CableSpec, ...]
    operational_space: OperationalSpaceSpec
    source: str = "<string>"
    body_index: dict[str, int] = field(default_factory=dict, compare=False, repr=False)
    frames: dict[str, BodyFrame] = field(default_factory=dict, compare=False, repr=False)

    @property
    def n(self) -> int:
        return sum(b.joint.dofs for b in self.bodies)

    @property
    def m(self) -> int:
        return len(self.cables)

    @property
    def p(self) -> int:
        return sum(b.joint.dofs for b in self.bodies if b.joint.actuated)

    def coordinate_names(self) -> list[str]:
        """One name per coordinate, ``<body>.<kind><axis>``, e.g. ``upper_arm.Rx`` (``<body>.R``
        or ``<body>.P`` for an arbitrary-axis joint)."""
        return [f"{b.name}.{label}" for b in self.bodies for label in coordinate_labels(b.joint.type)]


__all__ = [
    "ANGLES",
    "JOINT_TYPES",
    "OPERATIONAL_TYPES",
    "WORLD",
    "Attachment",
    "BodyFrame",
    "BodySpec",
    "CableSpec",
    "JointSpec",
    "OperationalPointSpec",
    "OperationalSpaceSpec",
    "RobotSpec",
]
