"""Reading the fields of a model file: typed access with `FILE: FIELD: what is wrong` errors,
and the readers of joints, bodies, cables and the operational space.

Each reader checks its own field, values against the physical ranges below (documented in
``models/README.md``); what needs the whole model (names, the tree, fixed bodies, frames) is
checked by :mod:`drake_cable.model.loader`. Nothing here touches Drake.
"""

from __future__ import annotations

import math
import unicodedata
from typing import Any

import numpy as np

from drake_cable.errors import ModelError
from drake_cable.files.text import describe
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
#: Physical ranges of the model's numbers (each finite, |value| within the bound): positions,
#: offsets and lengths [m] (CASPR's library: at most 300 m) …
LENGTH_MAX = 1e3
#: … masses [kg] (CASPR: at most 3e4 kg) …
MASS_MAX = 1e6
#: … inertia entries [kg·m²] (CASPR: at most 1e4) …
INERTIA_MAX = 1e9
#: … joint coordinates, their finite limits and fixed-frame angles [rad or m] …
COORDINATE_MAX = 1e3
#: … finite tension and effort bounds [N or N·m] (CASPR writes 1e10 for "unbounded"; .inf is
#: the unbounded value here) …
FORCE_MAX = 1e12
#: … swivel pulley radii [m] …
RADIUS_MAX = 10.0
#: … and entries of a direction (joint axis, pulley axis; normalised after reading).
DIRECTION_MAX = 1e6
#: Longest name (a body, a cable, the model) [characters].
NAME_MAX = 200
#: Most attachments of one cable route.
MAX_ROUTE = 100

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
            self.fail(key, f"expected a non-empty string, got {describe(value)}")
        return value

    def name(self, key: str = "name") -> str:
        """A name: a non-empty string of at most NAME_MAX printable characters."""
        value = self.string(key)
        if len(value) > NAME_MAX:
            self.fail(key, f"a name of {len(value)} characters is longer than {NAME_MAX}")
        if any(unicodedata.category(c) in ("Cc", "Cf", "Zl", "Zp") for c in value):
            self.fail(
                key, f"a name must not contain control characters or line breaks, got {describe(value)}"
            )
        return value

    def number(self, key: str, default: Any = ..., *, limit: float = math.inf, low: float | None = None,
               unit: str = "", allow_inf: str = "") -> float:  # fmt: skip
        """A number within [low, limit] (low = −limit unless given); ``allow_inf`` "+", "-" or
        "+-": which infinities mean "unbounded"."""
        return as_number(
            self.get(key, default), self, key, (-limit if low is None else low, limit, unit, allow_inf)
        )

    def boolean(self, key: str, default: bool) -> bool:
        value = self.get(key, default)
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {describe(value)}")
        return value

    def vector(self, key: str, length: int, default: Any = ..., *, limit: float = math.inf,
               low: float | None = None, unit: str = "", allow_inf: str = "") -> np.ndarray:  # fmt: skip
        """``length`` numbers, each as :meth:`number` (a bare number for length 1)."""
        value = self.get(key, default)
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if isinstance(value, (int, float)) and not isinstance(value, bool) and length == 1:
            value = [value]
        if not isinstance(value, (list, tuple)):
            self.fail(key, f"expected a list of {length} numbers, got {describe(value)}")
        if len(value) != length:
            self.fail(key, f"expected {length} numbers, got {len(value)}")
        bounds = (-limit if low is None else low, limit, unit, allow_inf)
        return np.array(
            [as_number(v, self, key, bounds, i) for i, v in enumerate(value)], dtype=float
        ).reshape(length)

    def sequence(self, key: str, *, min_length: int = 0) -> list:
        value = self.get(key)
        if not isinstance(value, list):
            self.fail(key, f"expected a list, got {type(value).__name__}")
        if len(value) < min_length:
            self.fail(key, f"expected at least {min_length} entries, got {len(value)}")
        return value


def as_number(value: Any, reader: Reader, key: str, bounds: tuple = (-math.inf, math.inf, "", ""),
              entry: int | None = None) -> float:  # fmt: skip
    """``value`` as a float within ``bounds`` = (low, high, unit, allowed infinities "+"/"-")."""
    low, high, unit, allow_inf = bounds
    what = f"entry {entry} " if entry is not None else ""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        reader.fail(key, f"{what}expected a number, got {describe(value)}")
    try:
        value = float(value)
    except OverflowError:
        reader.fail(key, f"{what}the number {describe(value)} is beyond the range of a double")
    if math.isinf(value) and ("+" if value > 0 else "-") in allow_inf:
        return value
    if not math.isfinite(value):
        unbounded = {"+": " (only +inf, for no upper bound)", "-": " (only -inf, for no lower bound)"}.get(
            allow_inf, ""
        )
        reader.fail(key, f"{what}expected a finite number, got {value}{unbounded}")
    if not low <= value <= high:
        u = f" {unit}" if unit else ""
        hint = " (write .inf for no bound)" if allow_inf else ""
        reader.fail(key, f"{what}must be in [{low:g}, {high:g}]{u}, got {value:g}{hint}")
    return value


def _direction(reader: Reader, key: str, what: str) -> np.ndarray:
    """A non-zero direction (normalised)."""
    axis = reader.vector(key, 3, limit=DIRECTION_MAX)
    norm = float(np.linalg.norm(axis))
    if not norm > 1e-12:
        reader.fail(key, f"{what} must be non-zero, got {axis.tolist()}")
    return axis / norm


def read_rotation(reader: Reader, key: str) -> np.ndarray:
    """``{rpy: [roll, pitch, yaw]}`` (R = Rz(yaw)·Ry(pitch)·Rx(roll), radians, the URDF/Drake
    convention) or ``{matrix: [[r11, r12, r13], [r21, ...], [...]]}`` (rows; orthonormal with
    det +1 to 1e-9, then re-orthonormalised)."""
    r = Reader(reader.file, reader.where(key), reader.get(key), ("rpy", "matrix"))
    if r.has("rpy") == r.has("matrix"):
        r.fail("", "give exactly one of rpy: [roll, pitch, yaw] or matrix: [[...], [...], [...]]")
    if r.has("rpy"):
        return rpy_to_rotation(r.vector("rpy", 3, limit=COORDINATE_MAX, unit="rad"))
    rows = r.get("matrix")
    if not isinstance(rows, list) or len(rows) != 3:
        r.fail("matrix", "expected 3 rows of 3 numbers")
    rr = Reader(
        r.file, r.where("matrix"), {f"row{i}": row for i, row in enumerate(rows)}, ("row0", "row1", "row2")
    )
    R = np.vstack([rr.vector(f"row{i}", 3, limit=2.0) for i in range(3)])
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
    location = r.vector("location", 3, [0.0, 0.0, 0.0], limit=LENGTH_MAX, unit="m")
    rotation = read_rotation(r, "rotation") if r.has("rotation") else np.eye(3)
    axis = None
    if jtype in AXIS_TYPES:
        axis = _direction(r, "axis", "the joint axis")
    elif r.has("axis"):
        r.fail("axis", f"only {' and '.join(AXIS_TYPES)} joints take an axis ({jtype} has fixed axes)")
    q_initial = r.vector("q_initial", n, [0.0] * n, limit=COORDINATE_MAX, unit="(rad or m)")
    q_min = r.vector("q_min", n, [-math.inf] * n, limit=COORDINATE_MAX, unit="(rad or m)", allow_inf="-")
    q_max = r.vector("q_max", n, [math.inf] * n, limit=COORDINATE_MAX, unit="(rad or m)", allow_inf="+")
    if np.any(q_min > q_max):
        r.fail("q_min", f"q_min {q_min.tolist()} exceeds q_max {q_max.tolist()}")
    actuated = r.boolean("actuated", False)
    if actuated and n == 0:
        r.fail("actuated", "a fixed joint has no coordinate to actuate")
    if not actuated and (r.has("effort_min") or r.has("effort_max")):
        r.fail("effort_min" if r.has("effort_min") else "effort_max", "set only on actuated joints")
    effort_min = r.vector("effort_min", n, [-math.inf] * n, limit=FORCE_MAX, unit="(N or N·m)", allow_inf="-")
    effort_max = r.vector("effort_max", n, [math.inf] * n, limit=FORCE_MAX, unit="(N or N·m)", allow_inf="+")
    if np.any(effort_min > effort_max):
        r.fail("effort_min", f"effort_min {effort_min.tolist()} exceeds effort_max")
    return JointSpec(
        jtype, parent, location, q_initial, q_min, q_max, actuated, effort_min, effort_max, rotation, axis
    )


def read_inertia(body: Reader) -> np.ndarray:
    value = body.get("inertia")
    if isinstance(value, dict):
        r = Reader(body.file, body.where("inertia"), value, ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
        ixx, iyy, izz = (r.number(k, limit=INERTIA_MAX, unit="kg·m²") for k in ("ixx", "iyy", "izz"))
        ixy, ixz, iyz = (r.number(k, 0.0, limit=INERTIA_MAX, unit="kg·m²") for k in ("ixy", "ixz", "iyz"))
    else:
        ixx, iyy, izz, ixy, ixz, iyz = body.vector("inertia", 6, limit=INERTIA_MAX, unit="kg·m²")
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def read_segment(reader: Reader, key: str) -> np.ndarray:
    seg = reader.get(key)
    if not isinstance(seg, list) or len(seg) != 2:
        reader.fail(key, "expected two points [[x, y, z], [x, y, z]]")
    sr = Reader(reader.file, reader.where(key), {"start": seg[0], "end": seg[1]}, ("start", "end"))
    return np.vstack([sr.vector(k, 3, limit=LENGTH_MAX, unit="m") for k in ("start", "end")])


def read_body(file: str, path: str, data: Any) -> BodySpec:
    r = Reader(file, path, data, ("name", "mass", "com", "inertia", "segment", "joint"))
    name = r.name()
    if name == WORLD:
        r.fail("name", f"{WORLD!r} is reserved for the fixed base")
    mass = r.number("mass")
    if mass < 0.0:
        r.fail("mass", f"negative mass {mass}")
    if mass > MASS_MAX:
        r.fail("mass", f"must be in [0, {MASS_MAX:g}] kg, got {mass:g}")
    com = r.vector("com", 3, [0.0, 0.0, 0.0], limit=LENGTH_MAX, unit="m")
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
        return Attachment("world", r.vector("world", 3, limit=LENGTH_MAX, unit="m"))
    if kind == "body":
        return Attachment("body", r.vector("point", 3, limit=LENGTH_MAX, unit="m"), body=r.string("body"))
    if not is_first:
        r.fail("pulley", "a swivel pulley can only be the first attachment of a route")
    p = Reader(file, r.where("pulley"), r.get("pulley"), ("point", "axis", "radius"))
    axis = _direction(p, "axis", "the entry axis")
    radius = p.number("radius", limit=RADIUS_MAX, low=0.0, unit="m")
    if radius <= 0.0:
        p.fail("radius", f"the pulley radius must be positive, got {radius}")
    return Attachment("pulley", p.vector("point", 3, limit=LENGTH_MAX, unit="m"), axis=axis, radius=radius)


def read_cable(file: str, path: str, data: Any) -> CableSpec:
    r = Reader(file, path, data, ("name", "f_min", "f_max", "route"))
    name = r.name()
    f_min = r.number("f_min", 0.0, limit=FORCE_MAX, unit="N")
    f_max = r.number("f_max", limit=FORCE_MAX, unit="N", allow_inf="+")
    if f_min < 0.0:
        r.fail("f_min", f"cables can only pull: f_min must be >= 0, got {f_min}")
    if f_min > f_max:
        r.fail("f_min", f"f_min ({f_min}) > f_max ({f_max})")
    items = r.sequence("route", min_length=2)
    if len(items) > MAX_ROUTE:
        r.fail("route", f"{len(items)} attachments is more than the {MAX_ROUTE} a cable route may have")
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
    offset = r.vector("offset", 3, [0.0, 0.0, 0.0], limit=LENGTH_MAX, unit="m")
    return OperationalPointSpec(r.string("body"), offset, _read_axes(r))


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
