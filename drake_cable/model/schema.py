"""The robot model file: its schema, its loader and its validation.

A model file is YAML (format documented in ``models/README.md``). :func:`load_spec` reads it
into frozen dataclasses (:class:`RobotSpec` and friends) and validates *everything* before any
plant is built, raising one :class:`~drake_cable.errors.ModelError` that names the file, the
field and what is wrong. Nothing here touches Drake.

Conventions (CASPR's, see ``models/README.md``): SI units; each body has exactly one joint to
its parent; ``location`` is the joint point in the parent frame; the generalised coordinates
are the joints' variables concatenated in the order the bodies appear in the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from drake_cable.errors import ModelError

#: Joint types and the single-DoF stack each is built from: (kind, axis) with kind "R"
#: (revolute) or "P" (prismatic). Translations act along the parent axes before rotations;
#: rotations compose intrinsically in the listed order (so spherical_xyz is Rx·Ry·Rz).
JOINT_TYPES: dict[str, tuple[tuple[str, str], ...]] = {
    "revolute_x": (("R", "x"),),
    "revolute_y": (("R", "y"),),
    "revolute_z": (("R", "z"),),
    "prismatic_x": (("P", "x"),),
    "prismatic_y": (("P", "y"),),
    "prismatic_z": (("P", "z"),),
    "spherical_xyz": (("R", "x"), ("R", "y"), ("R", "z")),
    "spatial_xyz": (("P", "x"), ("P", "y"), ("P", "z"), ("R", "x"), ("R", "y"), ("R", "z")),
    "planar_xy": (("P", "x"), ("P", "y"), ("R", "z")),
    "planar_xz": (("P", "x"), ("P", "z"), ("R", "y")),
}

WORLD = "world"
OPERATIONAL_TYPES = ("position", "pose")


@dataclass(frozen=True)
class JointSpec:
    """The joint that connects a body to its parent.

    Attributes:
        type: one of :data:`JOINT_TYPES`.
        parent: name of the parent body, or ``"world"``.
        location: joint point in the parent body frame [m], shape (3,).
        q_initial, q_min, q_max: per-DoF initial value and user limits (rad or m). The limits
            are data for the controller's avoidance terms, never enforced in the dynamics.
        actuated: whether every DoF of the joint is driven directly (hybrid robots).
        effort_min, effort_max: per-DoF effort bounds (N or N·m); ±inf when unbounded.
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

    @property
    def dofs(self) -> int:
        return len(JOINT_TYPES[self.type])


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
class Attachment:
    """One point of a cable route.

    ``kind`` is ``"world"`` (``point`` in world), ``"body"`` (``point`` in the frame of
    ``body``, measured from its origin) or ``"pulley"`` (a base swivel pulley: fixed point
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
class OperationalSpaceSpec:
    """The operational space x = s2(q).

    ``position``: the selected world ``axes`` (subset of "xyz", in that order) of the point at
    ``offset`` in the frame of ``body``. ``pose``: that point's world position followed by the
    body's roll-pitch-yaw angles (R = Rz·Ry·Rx), r = 6.
    """

    type: str
    body: str
    offset: np.ndarray
    axes: str

    @property
    def dimension(self) -> int:
        return 6 if self.type == "pose" else len(self.axes)


@dataclass(frozen=True)
class RobotSpec:
    """A validated robot model."""

    name: str
    description: str
    bodies: tuple[BodySpec, ...]
    cables: tuple[CableSpec, ...]
    operational_space: OperationalSpaceSpec
    source: str = "<string>"
    body_index: dict[str, int] = field(default_factory=dict, compare=False, repr=False)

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
        """One name per coordinate, ``<body>.<kind><axis>``, e.g. ``upper_arm.Rx``."""
        return [f"{b.name}.{k}{a}" for b in self.bodies for (k, a) in JOINT_TYPES[b.joint.type]]


# ---------------------------------------------------------------------------------------------
# Reading and validation
# ---------------------------------------------------------------------------------------------


class _Reader:
    """Typed access to one YAML mapping, raising ModelError with the field path."""

    def __init__(self, file: str, path: str, data: Any, allowed: tuple[str, ...]):
        self.file = file
        self.path = path
        if not isinstance(data, dict):
            self.fail("", f"expected a mapping, got {type(data).__name__}")
        unknown = sorted(set(data) - set(allowed))
        if unknown:
            self.fail(unknown[0], f"unknown field (allowed: {', '.join(allowed)})")
        self.data = data

    def where(self, key: str) -> str:
        if not key:
            return self.path
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, reason: str):
        raise ModelError(self.file, self.where(key), reason)

    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def get(self, key: str, default: Any = ..., *, required: bool = False) -> Any:
        if key not in self.data or self.data[key] is None:
            if required or default is ...:
                self.fail(key, "missing required field")
            return default
        return self.data[key]

    def string(self, key: str, default: Any = ...) -> str:
        value = self.get(key, default)
        if not isinstance(value, str) or not value:
            self.fail(key, f"expected a non-empty string, got {value!r}")
        return value

    def number(self, key: str, default: Any = ..., *, allow_inf: bool = False) -> float:
        value = self.get(key, default)
        return _as_number(value, self, key, allow_inf)

    def boolean(self, key: str, default: bool) -> bool:
        value = self.get(key, default)
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {value!r}")
        return value

    def vector(self, key: str, length: int, default: Any = ..., *, allow_inf: bool = False) -> np.ndarray:
        value = self.get(key, default)
        if isinstance(value, np.ndarray):
            return value
        if isinstance(value, (int, float)) and not isinstance(value, bool) and length == 1:
            value = [value]
        if not isinstance(value, (list, tuple)):
            self.fail(key, f"expected a list of {length} numbers, got {value!r}")
        if len(value) != length:
            self.fail(key, f"expected {length} numbers, got {len(value)}")
        return np.array([_as_number(v, self, key, allow_inf) for v in value], dtype=float)


def _as_number(value: Any, reader: _Reader, key: str, allow_inf: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        reader.fail(key, f"expected a number, got {value!r}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        reader.fail(key, f"expected a finite number, got {value}")
    return value


def _list(reader: _Reader, key: str, *, min_length: int = 0) -> list:
    value = reader.get(key)
    if not isinstance(value, list):
        reader.fail(key, f"expected a list, got {type(value).__name__}")
    if len(value) < min_length:
        reader.fail(key, f"expected at least {min_length} entries, got {len(value)}")
    return value


def _read_inertia(body: _Reader) -> np.ndarray:
    value = body.get("inertia")
    if isinstance(value, dict):
        r = _Reader(body.file, body.where("inertia"), value, ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
        ixx, iyy, izz = r.number("ixx"), r.number("iyy"), r.number("izz")
        ixy, ixz, iyz = r.number("ixy", 0.0), r.number("ixz", 0.0), r.number("iyz", 0.0)
    else:
        v = body.vector("inertia", 6)
        ixx, iyy, izz, ixy, ixz, iyz = v
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _check_inertia(body: _Reader, mass: float, inertia: np.ndarray) -> None:
    if mass == 0.0:
        if np.any(inertia != 0.0):
            body.fail("inertia", "a body with zero mass must have zero inertia")
        return
    eig = np.linalg.eigvalsh(inertia)
    if eig[0] <= 0.0:
        body.fail(
            "inertia",
            f"not positive definite (principal moments {np.array2string(eig, precision=6)})",
        )
    tol = 1e-12 * eig[-1]
    i1, i2, i3 = eig
    if i1 + i2 < i3 - tol:
        body.fail(
            "inertia",
            f"violates the triangle inequality of principal moments ({i1:.6g} + {i2:.6g} < {i3:.6g})",
        )


def _read_joint(file: str, path: str, data: Any) -> JointSpec:
    r = _Reader(
        file,
        path,
        data,
        (
            "type",
            "parent",
            "location",
            "q_initial",
            "q_min",
            "q_max",
            "actuated",
            "effort_min",
            "effort_max",
        ),
    )
    jtype = r.string("type")
    if jtype not in JOINT_TYPES:
        r.fail("type", f"unknown joint type {jtype!r} (known: {', '.join(JOINT_TYPES)})")
    dofs = len(JOINT_TYPES[jtype])
    parent = r.string("parent")
    location = r.vector("location", 3, [0.0, 0.0, 0.0])
    q_initial = r.vector("q_initial", dofs, [0.0] * dofs)
    q_min = r.vector("q_min", dofs, [-math.inf] * dofs, allow_inf=True)
    q_max = r.vector("q_max", dofs, [math.inf] * dofs, allow_inf=True)
    if np.any(q_min > q_max):
        r.fail("q_min", f"q_min {q_min.tolist()} exceeds q_max {q_max.tolist()}")
    actuated = r.boolean("actuated", False)
    if not actuated and (r.has("effort_min") or r.has("effort_max")):
        r.fail("effort_min" if r.has("effort_min") else "effort_max", "set only on actuated joints")
    effort_min = r.vector("effort_min", dofs, [-math.inf] * dofs, allow_inf=True)
    effort_max = r.vector("effort_max", dofs, [math.inf] * dofs, allow_inf=True)
    if np.any(effort_min > effort_max):
        r.fail("effort_min", f"effort_min {effort_min.tolist()} exceeds effort_max")
    return JointSpec(jtype, parent, location, q_initial, q_min, q_max, actuated, effort_min, effort_max)


def _read_body(file: str, path: str, data: Any) -> BodySpec:
    r = _Reader(file, path, data, ("name", "mass", "com", "inertia", "segment", "joint"))
    name = r.string("name")
    if name == WORLD:
        r.fail("name", f"{WORLD!r} is reserved for the fixed base")
    mass = r.number("mass")
    if mass < 0.0:
        r.fail("mass", f"negative mass {mass}")
    com = r.vector("com", 3, [0.0, 0.0, 0.0])
    inertia = _read_inertia(r) if r.has("inertia") else np.zeros((3, 3))
    if not r.has("inertia") and mass > 0.0:
        r.fail("inertia", "missing required field (a body with mass needs an inertia)")
    _check_inertia(r, mass, inertia)
    segment = None
    if r.has("segment"):
        seg = r.get("segment")
        if not isinstance(seg, list) or len(seg) != 2:
            r.fail("segment", "expected two points [[x, y, z], [x, y, z]]")
        sr = _Reader(file, r.where("segment"), {"start": seg[0], "end": seg[1]}, ("start", "end"))
        segment = np.vstack([sr.vector("start", 3), sr.vector("end", 3)])
    joint = _read_joint(file, r.where("joint"), r.get("joint"))
    return BodySpec(name, mass, com, inertia, segment, joint)


def _read_attachment(file: str, path: str, data: Any, is_first: bool) -> Attachment:
    r = _Reader(file, path, data, ("world", "body", "point", "pulley"))
    kinds = [k for k in ("world", "body", "pulley") if r.has(k)]
    if len(kinds) != 1:
        r.fail(
            "",
            "an attachment is exactly one of {world: [x,y,z]}, {body: NAME, point: [x,y,z]}"
            " or {pulley: {point, axis, radius}}",
        )
    kind = kinds[0]
    if kind != "body" and r.has("point"):
        r.fail("point", f"'point' belongs to body attachments, not {kind}")
    if kind == "world":
        return Attachment("world", r.vector("world", 3))
    if kind == "body":
        return Attachment("body", r.vector("point", 3), body=r.string("body"))
    if not is_first:
        r.fail("pulley", "a swivel pulley can only be the first attachment of a route")
    p = _Reader(file, r.where("pulley"), r.get("pulley"), ("point", "axis", "radius"))
    axis = p.vector("axis", 3)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        p.fail("axis", "the entry axis must be non-zero")
    radius = p.number("radius")
    if radius <= 0.0:
        p.fail("radius", f"the pulley radius must be positive, got {radius}")
    return Attachment("pulley", p.vector("point", 3), axis=axis / norm, radius=radius)


def _read_cable(file: str, path: str, data: Any) -> CableSpec:
    r = _Reader(file, path, data, ("name", "f_min", "f_max", "route"))
    name = r.string("name")
    f_min = r.number("f_min", 0.0)
    f_max = r.number("f_max", allow_inf=True)
    if f_min < 0.0:
        r.fail("f_min", f"cables can only pull: f_min must be >= 0, got {f_min}")
    if f_min > f_max:
        r.fail("f_min", f"f_min ({f_min}) > f_max ({f_max})")
    items = _list(r, "route", min_length=2)
    route = tuple(
        _read_attachment(file, f"{r.where('route')}[{i}]", item, i == 0) for i, item in enumerate(items)
    )
    if route[0].kind == "pulley" and route[1].kind != "body":
        r.fail("route[1]", "the attachment after a swivel pulley must be a body point")
    if all(a.kind != "body" for a in route):
        r.fail("route", "a cable must attach to at least one body")
    return CableSpec(name, f_min, f_max, route)


def _read_operational_space(file: str, data: Any) -> OperationalSpaceSpec:
    r = _Reader(file, "operational_space", data, ("type", "body", "offset", "axes"))
    otype = r.string("type")
    if otype not in OPERATIONAL_TYPES:
        r.fail("type", f"unknown operational space type {otype!r} (known: position, pose)")
    body = r.string("body")
    offset = r.vector("offset", 3, [0.0, 0.0, 0.0])
    if otype == "pose":
        if r.has("axes"):
            r.fail("axes", "a pose space always has all six coordinates; drop 'axes'")
        axes = "xyz"
    else:
        axes = r.string("axes", "xyz")
        if any(a not in "xyz" for a in axes) or len(set(axes)) != len(axes):
            r.fail("axes", f"expected a non-repeating subset of 'xyz', got {axes!r}")
        axes = "".join(a for a in "xyz" if a in axes)
    return OperationalSpaceSpec(otype, body, offset, axes)


def _check_tree(file: str, bodies: list[BodySpec]) -> list[BodySpec]:
    """Check parents exist and the parent relation is a tree rooted at the world."""
    names = {b.name: i for i, b in enumerate(bodies)}
    for i, b in enumerate(bodies):
        if b.joint.parent != WORLD and b.joint.parent not in names:
            raise ModelError(
                file,
                f"bodies[{i}].joint.parent",
                f"unknown parent body {b.joint.parent!r} (known: {WORLD}, {', '.join(names)})",
            )
    for i, b in enumerate(bodies):
        seen = [b.name]
        parent = b.joint.parent
        while parent != WORLD:
            if parent in seen:
                cycle = " -> ".join(seen + [parent])
                raise ModelError(file, f"bodies[{i}].joint.parent", f"the joint tree has a cycle: {cycle}")
            seen.append(parent)
            parent = bodies[names[parent]].joint.parent
    return bodies


def parse_spec(data: Any, source: str = "<string>") -> RobotSpec:
    """Validate already-parsed YAML data and return a :class:`RobotSpec`."""
    r = _Reader(source, "", data, ("name", "description", "bodies", "cables", "operational_space"))
    name = r.string("name")
    description = r.get("description", "")
    if not isinstance(description, str):
        r.fail("description", "expected a string")
    bodies = [
        _read_body(source, f"bodies[{i}]", item) for i, item in enumerate(_list(r, "bodies", min_length=1))
    ]
    seen: dict[str, int] = {}
    for i, b in enumerate(bodies):
        if b.name in seen:
            raise ModelError(
                source, f"bodies[{i}].name", f"duplicate body name {b.name!r} (also bodies[{seen[b.name]}])"
            )
        seen[b.name] = i
    _check_tree(source, bodies)
    cables = [
        _read_cable(source, f"cables[{i}]", item) for i, item in enumerate(_list(r, "cables", min_length=1))
    ]
    cable_names: dict[str, int] = {}
    for i, c in enumerate(cables):
        if c.name in cable_names:
            raise ModelError(
                source,
                f"cables[{i}].name",
                f"duplicate cable name {c.name!r} (also cables[{cable_names[c.name]}])",
            )
        cable_names[c.name] = i
        for j, a in enumerate(c.route):
            if a.kind == "body" and a.body not in seen:
                raise ModelError(
                    source,
                    f"cables[{i}].route[{j}].body",
                    f"unknown body {a.body!r} (known: {', '.join(seen)})",
                )
    op = _read_operational_space(source, r.get("operational_space"))
    if op.body not in seen:
        raise ModelError(
            source, "operational_space.body", f"unknown body {op.body!r} (known: {', '.join(seen)})"
        )
    return RobotSpec(
        name=name,
        description=description,
        bodies=tuple(bodies),
        cables=tuple(cables),
        operational_space=op,
        source=source,
        body_index=seen,
    )


def load_spec(path: str | Path) -> RobotSpec:
    """Read and validate a model file. Raises :class:`ModelError` on any problem."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ModelError(str(path), "", f"cannot read the model file ({exc.strerror})") from None
    return parse_spec_text(text, str(path))


def parse_spec_text(text: str, source: str = "<string>") -> RobotSpec:
    """Parse and validate model-file YAML text."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ModelError(source, "", f"not valid YAML: {exc}") from None
    return parse_spec(data, source)
