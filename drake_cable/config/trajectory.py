"""Settings of the reference trajectory (a scenario's ``trajectory`` section) and their checks.

The formulas, sizes and planes of the shapes are in docs/trajectories.md and
:mod:`drake_cable.trajectories`; every trajectory starts at the robot's x0 = s2(q_initial).
"""

from dataclasses import dataclass, field

import numpy as np

from drake_cable.config.checks import Problems, finite, finite_list, integer, one_of, positive

__all__ = ["FRAMES", "MAX_DURATION", "SHAPES", "OrientationConfig", "TrajectoryConfig", "plane_problem"]

#: The reference shapes (:func:`drake_cable.trajectories.make_trajectory` builds each).
SHAPES = (
    "star",
    "rose",
    "cylinder_sine",
    "spherical_helix",
    "circle",
    "toroidal",
    "rectangular",
    "waypoints",
    "csv",
    "hold",
)
#: How way points and CSV samples are given: offsets from the start, or world positions.
FRAMES = ("start", "world")
#: Longest run or trajectory [s] (a day).
MAX_DURATION = 86_400.0
_SIZE_MAX = 1e3  # [m] largest size of a path
_COUNT_MAX = 10_000


#: Two plane vectors closer to parallel than this (sine of their angle) are refused.
_PARALLEL_SINE = 1e-3


def plane_problem(plane) -> str | None:
    """Why ``plane`` is neither two distinct world axes (``"xz"``) nor two finite, non-zero,
    non-parallel world 3-vectors ``[u, w]``; None if it is one of them."""
    if isinstance(plane, str):
        if len(plane) == 2 and plane[0] != plane[1] and set(plane) <= set("xyz"):
            return None
        return f"must be two distinct letters of 'x', 'y', 'z' (e.g. 'xz'), got {plane!r}"
    want = "must be two distinct letters of 'x', 'y', 'z' (e.g. 'xz') or two world vectors [[ux, uy, uz], [wx, wy, wz]]"
    try:
        a, b = (np.asarray(v, dtype=float) for v in plane)
    except (TypeError, ValueError):
        return f"{want}, got {plane!r}"
    if a.shape != (3,) or b.shape != (3,) or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return f"{want}, got {plane!r}"
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    if na == 0.0 or nb == 0.0 or np.linalg.norm(np.cross(a, b)) <= _PARALLEL_SINE * na * nb:
        return f"must be two non-zero, non-parallel vectors, got {plane!r}"
    return None


@dataclass
class OrientationConfig:
    """Orientation path of a pose trajectory: R_d = Rot_W(axis, amplitude·sin(2π·cycles·σ))·R0,
    R0 the start orientation (see :class:`drake_cable.trajectories.OrientationPath`)."""

    axis: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    amplitude: float = 0.0
    cycles: float = 1.0

    def problems(self) -> Problems:
        out: Problems = []
        reason = finite_list(self.axis, 3, -_SIZE_MAX, _SIZE_MAX)
        if reason is None and not any(self.axis):
            reason = "must be a non-zero vector"
        if reason:
            out.append(("axis", reason))
        for name, low in (("amplitude", -10.0), ("cycles", 0.0)):
            reason = finite(getattr(self, name), low, 1e4 if name == "cycles" else 10.0)
            if reason:
                out.append((name, reason))
        return out


@dataclass
class TrajectoryConfig:
    """The reference trajectory; it always starts at the robot's x0 = s2(q_initial).

    ``shape`` selects the path (formulas in docs/trajectories.md); unset parameters take the
    shape's defaults. ``vertices`` (star) are 2-D plane offsets from x0. Sizes in m, durations in s.
    The plane of a planar shape: ``plane``, two world axes (``"xz"``: u = x̂, w = ẑ), or
    ``plane_vectors``, two world vectors [u, w] (u along the first, w the second made orthogonal
    to it, n = u × w), for a plane that is not a pair of world axes.

    A user's own trajectory (:mod:`drake_cable.trajectories.samples`): ``waypoints`` take
    ``points`` (rows of x, y, z or x, y, z, roll, pitch, yaw after the start) and
    ``segment_durations``; ``csv`` takes ``file`` (columns t, x, y, z[, roll, pitch, yaw], a path
    relative to the scenario file). ``frame``: ``start`` (offsets from x0, the default) or
    ``world``. For both, ``duration`` must be the data's last time.
    """

    shape: str = "star"
    duration: float = 5.0
    plane: str | None = None
    plane_vectors: list[list[float]] | None = None
    amplitude: float | None = None
    petals: int | None = None
    radius: float | None = None
    height: float | None = None
    waves: int | None = None
    turns: float | None = None
    major_radius: float | None = None
    minor_radius: float | None = None
    windings: int | None = None
    width: float | None = None
    scale: float = 1.0
    vertices: list[list[float]] | None = None
    points: list[list[float]] | None = None
    segment_durations: list[float] | None = None
    file: str | None = None
    frame: str = "start"
    orientation: OrientationConfig = field(default_factory=OrientationConfig)

    def problems(self) -> Problems:
        out: Problems = []
        reason = one_of(self.shape, SHAPES, "shape")
        if reason:
            out.append(("shape", reason))
        reason = positive(self.duration, MAX_DURATION)
        if reason:
            out.append(("duration", reason))
        if self.plane is not None:
            reason = plane_problem(self.plane)
            if reason:
                out.append(("plane", reason))
        if self.plane_vectors is not None:
            reason = plane_problem(self.plane_vectors)
            if reason is None and self.plane is not None:
                reason = "give plane or plane_vectors, not both"
            if reason:
                out.append(("plane_vectors", reason))
        for name in ("amplitude", "radius", "height", "turns", "major_radius", "minor_radius", "width"):
            value = getattr(self, name)
            if value is not None:
                reason = positive(value, _SIZE_MAX)
                if reason:
                    out.append((name, reason))
        for name in ("petals", "waves", "windings"):
            value = getattr(self, name)
            if value is not None:
                reason = integer(value, 1, _COUNT_MAX)
                if reason:
                    out.append((name, reason))
        reason = positive(self.scale, _SIZE_MAX)
        if reason:
            out.append(("scale", reason))
        for name, widths in (("vertices", (2,)), ("points", (3, 6))):
            rows = getattr(self, name)
            if rows is not None:
                if not isinstance(rows, list) or not rows:
                    out.append((name, "must be a non-empty list of points"))
                    continue
                width = len(rows[0]) if isinstance(rows[0], list) and len(rows[0]) in widths else widths[0]
                for i, row in enumerate(rows):
                    reason = finite_list(row, width, -_SIZE_MAX, _SIZE_MAX)
                    if reason:
                        if len(widths) > 1:
                            reason += " (every row x, y, z, or every row x, y, z, roll, pitch, yaw)"
                        out.append((f"{name}[{i}]", reason))
                        break
        if self.segment_durations is not None:
            reason = finite_list(self.segment_durations, None, 0.0, MAX_DURATION)
            if reason is None and (not self.segment_durations or min(self.segment_durations) <= 0.0):
                reason = "must be positive durations"
            if reason:
                out.append(("segment_durations", reason))
        if self.shape == "waypoints" and (not self.points or not self.segment_durations):
            out.append(("points", "waypoints need 'points' (after the start) and 'segment_durations'"))
        if self.shape == "csv" and not (isinstance(self.file, str) and self.file):
            out.append(("file", "shape csv needs 'file', a CSV of t, x, y, z[, roll, pitch, yaw]"))
        reason = one_of(self.frame, FRAMES, "frame")
        if reason:
            out.append(("frame", reason))
        out += [(f"orientation.{f}", r) for f, r in self.orientation.problems()]
        return out
