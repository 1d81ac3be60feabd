"""Reading the fields of a model file: typed access with `FILE: FIELD: what is wrong` errors,
and the readers of joints, bodies, cables and the operational space.

Each reader checks its own field; what needs the whole model (names, the tree, fixed bodies,
frames) is checked by :mod:`drake_cable.model.loader`. Nothing here touches Drake.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from drake_cable.errors import ModelError
from drake_cable.model.inertia import inertia_problem
from drake_cable.model.joint_types import AXIS_TYPES, FIXED, JOINT_TYPES, dofs, refusal
from drake_cable.model.schema import (
    ANGLES,
    OPERATIONAL_TYPES,
    WORLD,
    Attachment,
    BodySpec,
    CableSpec,
    JointSpec,
    OperationalPointSpec,
    OperationalSpaceSpec,
)
from drake_cable.rotations import rpy_to_rotation

#: Largest |RᵀR − I| entry accepted for a given rotation matrix (it is then re-orthonormalised).
ROTATION_TOLERANCE = 1e-9

JOINT_FIELDS = (
    "type",
    "parent",
    "location",
    "rotation",
    "axis",
    "q_initial",
    "q_min",
    "q_max",
    "actuated",
    "effort_min",
    "effort_max",
)


class Reader:
    """Typed access to one YAML mapping, raising ModelError with the field path."""

    def __init__(self, file: str, path: str, data: Any, allowed: tuple[str, ...]):
        self.file = file
        self.path = path
        if not isinstance(data, dict):
            self.fail("", f"expected a mapping, got {type(data).__name__}")
        unknown = sorted(set(data) - set(allowed), key=str)
        if unknown:
            self.fail(str(unknown[0]), f"unknown field (allowed: {', '.join(allowed)})")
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
        return as_number(self.get(key, default), self, key, allow_inf)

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
        return np.array([as_number(v, self, key, allow_inf) for v in value], dtype=float).reshape(length)

    def sequence(self, key: str, *, min_length: int = 0) -> list:
        value = self.get(key)
        if not isinstance(value, list):
            self.fail(key, f"expected a list, got {type(value).__name__}")
        if len(value) < min_length:
            self.fail(key, f"expected at least {min_length} entries, got {len(value)}")
        return value


def as_number(value: Any, reader: Reader, key: str, allow_inf: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        reader.fail(key, f"expected a number, got {value!r}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        reader.fail(key, f"expected a finite number, got {value}")
    return value


def read_rotation(reader: Reader, key: str) -> np.ndarray:
    """``{rpy: [roll, pitch, yaw]}`` (R = Rz(yaw)·Ry(pitch)·Rx(roll), radians, the URDF/Drake
    convention) or ``{matrix: [[r11, r12, r13], [r21, ...], [...]]}`` (rows; orthonormal with
    det +1 to 1e-9, then re-orthonormalised)."""
    r = Reader(reader.file, reader.where(key), reader.get(key), ("rpy", "matrix"))
    if r.has("rpy") == r.has("matrix"):
        r.fail("", "give exactly one of rpy: [roll, pitch, yaw] or matrix: [[...], [...], [...]]")
    if r.has("rpy"):
        return rpy_to_rotation(r.vector("rpy", 3))
    rows = r.get("matrix")
    if not isinstance(rows, list) or len(rows) != 3:
        r.fail("matrix", "expected 3 rows of 3 numbers")
    rr = Reader(
        r.file, r.where("matrix"), {f"row{i}": row for i, row in enumerate(rows)}, ("row0", "row1", "row2")
    )
    R = np.vstack([rr.vector(f"row{i}", 3) for i in range(3)])
    error = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if error > ROTATION_TOLERANCE or np.linalg.det(R) <= 0.0:
        r.fail(
            "matrix",
            f"not a rotation matrix (max |RᵀR − I| = {error:.3g}, det = {np.linalg.det(R):.6g}; "
            f"need orthonormal rows to {ROTATION_TOLERANCE:g} and det = +1)",
        )
    if error > 0.0:  # the nearest rotation (polar factor), so that Drake accepts it
        U, _, Vt = np.linalg.svd(R)
        R = U @ Vt
    return R


def read_joint(file: str, path: str, data: Any, *, default_parent: str | None = None) -> JointSpec:
    """A joint mapping (``bodies[i].joint``); ``default_parent`` makes ``parent`` optional."""
    r = Reader(file, path, data, JOINT_FIELDS)
    jtype = r.string("type")
    if jtype != FIXED and jtype not in JOINT_TYPES:
        why = refusal(jtype)
        if why is not None:
            r.fail("type", f"joint type {jtype!r}: {why}")
        r.fail("type", f"unknown joint type {jtype!r} (known: {', '.join(JOINT_TYPES)}, {FIXED})")
    n = dofs(jtype)
    parent = r.string("parent") if default_parent is None or r.has("parent") else default_parent
    location = r.vector("location", 3, [0.0, 0.0, 0.0])
    rotation = read_rotation(r, "rotation") if r.has("rotation") else np.eye(3)
    axis = None
    if jtype in AXIS_TYPES:
        axis = r.vector("axis", 3)
        norm = float(np.linalg.norm(axis))
        if not norm > 1e-12:
            r.fail("axis", f"the joint axis must be non-zero, got {axis.tolist()}")
        axis = axis / norm
    elif r.has("axis"):
        r.fail("axis", f"only {' and '.join(AXIS_TYPES)} joints take an axis ({jtype} has fixed axes)")
    q_initial = r.vector("q_initial", n, [0.0] * n)
    q_min = r.vector("q_min", n, [-math.inf] * n, allow_inf=True)
    q_max = r.vector("q_max", n, [math.inf] * n, allow_inf=True)
    if np.any(q_min > q_max):
        r.fail("q_min", f"q_min {q_min.tolist()} exceeds q_max {q_max.tolist()}")
    actuated = r.boolean("actuated", False)
    if actuated and n == 0:
        r.fail("actuated", "a fixed joint has no coordinate to actuate")
    if not actuated and (r.has("effort_min") or r.has("effort_max")):
        r.fail("effort_min" if r.has("effort_min") else "effort_max", "set only on actuated joints")
    effort_min = r.vector("effort_min", n, [-math.inf] * n, allow_inf=True)
    effort_max = r.vector("effort_max", n, [math.inf] * n, allow_inf=True)
    if np.any(effort_min > effort_max):
        r.fail("effort_min", f"effort_min {effort_min.tolist()} exceeds effort_max")
    return JointSpec(
        jtype, parent, location, q_initial, q_min, q_max, actuated, effort_min, effort_max, rotation, axis
    )


def read_inertia(body: Reader) -> np.ndarray:
    value = body.get("inertia")
    if isinstance(value, dict):
        r = Reader(body.file, body.where("inertia"), value, ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
        ixx, iyy, izz = r.number("ixx"), r.number("iyy"), r.number("izz")
        ixy, ixz, iyz = r.number("ixy", 0.0), r.number("ixz", 0.0), r.number("iyz", 0.0)
    else:
        ixx, iyy, izz, ixy, ixz, iyz = body.vector("inertia", 6)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def read_segment(reader: Reader, key: str) -> np.ndarray:
    seg = reader.get(key)
    if not isinstance(seg, list) or len(seg) != 2:
        reader.fail(key, "expected two points [[x, y, z], [x, y, z]]")
    sr = Reader(reader.file, reader.where(key), {"start": seg[0], "end": seg[1]}, ("start", "end"))
    return np.vstack([sr.vector("start", 3), sr.vector("end", 3)])


def read_body(file: str, path: str, data: Any) -> BodySpec:
    r = Reader(file, path, data, ("name", "mass", "com", "inertia", "segment", "joint"))
    name = r.string("name")
    if name == WORLD:
        r.fail("name", f"{WORLD!r} is reserved for the fixed base")
    mass = r.number("mass")
    if mass < 0.0:
        r.fail("mass", f"negative mass {mass}")
    com = r.vector("com", 3, [0.0, 0.0, 0.0])
    inertia = read_inertia(r) if r.has("inertia") else np.zeros((3, 3))
    if not r.has("inertia") and mass > 0.0:
        r.fail("inertia", "missing required field (a body with mass needs an inertia)")
    problem = inertia_problem(mass, inertia)
    if problem is not None:
        r.fail("inertia", problem)
    segment = read_segment(r, "segment") if r.has("segment") else None
    joint = read_joint(file, r.where("joint"), r.get("joint"))
    return BodySpec(name, mass, com, inertia, segment, joint)


def read_attachment(file: str, path: str, data: Any, is_first: bool) -> Attachment:
    r = Reader(file, path, data, ("world", "body", "point", "pulley"))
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
    p = Reader(file, r.where("pulley"), r.get("pulley"), ("point", "axis", "radius"))
    axis = p.vector("axis", 3)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        p.fail("axis", "the entry axis must be non-zero")
    radius = p.number("radius")
    if radius <= 0.0:
        p.fail("radius", f"the pulley radius must be positive, got {radius}")
    return Attachment("pulley", p.vector("point", 3), axis=axis / norm, radius=radius)


def read_cable(file: str, path: str, data: Any) -> CableSpec:
    r = Reader(file, path, data, ("name", "f_min", "f_max", "route"))
    name = r.string("name")
    f_min = r.number("f_min", 0.0)
    f_max = r.number("f_max", allow_inf=True)
    if f_min < 0.0:
        r.fail("f_min", f"cables can only pull: f_min must be >= 0, got {f_min}")
    if f_min > f_max:
        r.fail("f_min", f"f_min ({f_min}) > f_max ({f_max})")
    items = r.sequence("route", min_length=2)
    route = tuple(
        read_attachment(file, f"{r.where('route')}[{i}]", item, i == 0) for i, item in enumerate(items)
    )
    if route[0].kind == "pulley" and route[1].kind != "body":
        r.fail("route[1]", "the attachment after a swivel pulley must be a body point")
    return CableSpec(name, f_min, f_max, route)


def _read_axes(r: Reader, key: str = "axes") -> str:
    axes = r.string(key, "xyz")
    if any(a not in "xyz" for a in axes) or len(set(axes)) != len(axes):
        r.fail(key, f"expected a non-repeating subset of 'xyz', got {axes!r}")
    return "".join(a for a in "xyz" if a in axes)


def _read_angles(r: Reader) -> tuple[str, ...]:
    value = r.get("angles", list(ANGLES))
    if isinstance(value, str):
        value = [value]
    if (
        not isinstance(value, list)
        or not value
        or any(a not in ANGLES for a in value)
        or len(set(value)) != len(value)
    ):
        r.fail("angles", f"expected a non-repeating, non-empty subset of {list(ANGLES)}, got {value!r}")
    return tuple(a for a in ANGLES if a in value)


def _read_point(r: Reader) -> OperationalPointSpec:
    return OperationalPointSpec(r.string("body"), r.vector("offset", 3, [0.0, 0.0, 0.0]), _read_axes(r))


def read_operational_space(file: str, data: Any) -> OperationalSpaceSpec:
    """The ``operational_space`` mapping (body names not yet resolved against the model)."""
    fields = ("type", "body", "offset", "axes", "angles", "points")
    r = Reader(file, "operational_space", data, fields)
    otype = r.string("type")
    if otype not in OPERATIONAL_TYPES:
        r.fail("type", f"unknown operational space type {otype!r} (known: {', '.join(OPERATIONAL_TYPES)})")
    allowed = {
        "position": ("body", "offset", "axes"),
        "pose": ("body", "offset", "axes", "angles"),
        "orientation": ("body", "angles"),
        "points": ("points",),
    }[otype]
    for key in fields[1:]:
        if key not in allowed and r.has(key):
            r.fail(key, f"not a field of a {otype} space (its fields: {', '.join(allowed)})")
    if otype == "points":
        items = r.sequence("points", min_length=1)
        points = tuple(
            _read_point(Reader(file, f"operational_space.points[{i}]", item, ("body", "offset", "axes")))
            for i, item in enumerate(items)
        )
        first = points[0]
        return OperationalSpaceSpec(otype, first.body, first.offset, first.axes, (), points)
    if otype == "orientation":
        return OperationalSpaceSpec(otype, r.string("body"), np.zeros(3), "", _read_angles(r), ())
    point = _read_point(r)
    angles = _read_angles(r) if otype == "pose" else ()
    return OperationalSpaceSpec(otype, point.body, point.offset, point.axes, angles, (point,))
