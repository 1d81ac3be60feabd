"""The base of the reference trajectories: input checks, planes, the quintic time scaling,
:class:`Trajectory` and :class:`Hold`.

Operational-space reference trajectories x_d(t), ẋ_d(t), ẍ_d(t) (TCST 2023, the experiments' shapes).

Conventions (every formula is written down in ``docs/trajectories.md``):

* Position trajectories have dimension 3: world x, y, z [m], velocities [m/s], accelerations
  [m/s²].
* Pose trajectories have dimension 6: x = [p (3), roll, pitch, yaw] [m, rad] with
  R = Rz(yaw)·Ry(pitch)·Rx(roll) (Drake's RollPitchYaw), but the velocity and acceleration are
  [ṗ, ω_W] and [p̈, ω̇_W]: ω_W is the world-frame angular velocity [rad/s], not the angle rates,
  as the angular rows of the operational Jacobian are.
* Every trajectory starts exactly at its start point, at rest, and ends at rest. Before t = 0 it
  is evaluated at t = 0; after its duration it holds the final value with zero velocity and
  acceleration.
* Time scaling is the rest-to-rest quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T.
* A plane is a 2-letter string of distinct world axes, e.g. ``"xz"``: in-plane axes u = x̂,
  w = ẑ and normal n = u × w = −ŷ.

Bad input raises :class:`~drake_cable.errors.TrajectoryError` naming the parameter.
"""

from __future__ import annotations

import math

import numpy as np

from drake_cable.config.trajectory import plane_problem
from drake_cable.errors import TrajectoryError

_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}
TWO_PI = 2.0 * math.pi

# CASPR's BMArm `star_m` way points in plane coordinates (u, w) [m] and segment durations [s].
BMARM_STAR_VERTICES = (
    (0.0, 0.0),
    (0.075, 0.0),
    (-0.046, -0.088),
    (0.0, 0.054),
    (0.046, -0.088),
    (-0.075, 0.0),
    (0.0, 0.0),
)
BMARM_STAR_DURATIONS = (0.5, 1.0, 1.0, 1.0, 1.0, 0.5)


# --------------------------------------------------------------------------- input checks


def check_scalar(value, name: str) -> float:
    """``value`` as a finite float, else TrajectoryError naming ``name``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise TrajectoryError(f"{name} must be finite, got {x}")
    return x


def check_positive(value, name: str) -> float:
    x = check_scalar(value, name)
    if x <= 0.0:
        raise TrajectoryError(f"{name} must be > 0, got {x}")
    return x


def check_non_negative(value, name: str) -> float:
    x = check_scalar(value, name)
    if x < 0.0:
        raise TrajectoryError(f"{name} must be >= 0, got {x}")
    return x


def check_count(value, name: str) -> int:
    """A positive integer (so that the path closes), else TrajectoryError."""
    x = check_positive(value, name)
    if x != round(x):
        raise TrajectoryError(f"{name} must be a positive integer, got {x}")
    return int(round(x))


def check_array(value, name: str, shape: tuple) -> np.ndarray:
    """``value`` as a finite float array of ``shape`` (None = any length), else TrajectoryError."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{name} must be numeric, got {value!r}") from None
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape)):
        want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
        raise TrajectoryError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise TrajectoryError(f"{name} must be finite, got {a.tolist()}")
    return a


def parse_plane(plane) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World unit vectors (u, w, n = u × w) of a plane: a string of two world axes such as
    ``"xz"`` (n = −ŷ), or two world vectors ``[u, w]`` (any length, not parallel): u along the
    first, w the second made orthogonal to it (Gram-Schmidt), n = u × w."""
    reason = plane_problem(plane)
    if reason:
        raise TrajectoryError(f"plane {reason}")
    if isinstance(plane, str):
        u, w = _AXES[plane[0]], _AXES[plane[1]]
        return u.copy(), w.copy(), np.cross(u, w)
    a, b = (np.asarray(v, dtype=float) for v in plane)
    u = a / np.linalg.norm(a)
    w = b - (b @ u) * u
    w = w / np.linalg.norm(w)
    return u, w, np.cross(u, w)


# --------------------------------------------------------------------------- time scaling


def quintic_time_scaling(t, T) -> tuple[float, float, float]:
    """Rest-to-rest quintic (s, ṡ [1/s], s̈ [1/s²]) at time t [s] of a motion lasting T [s].

    s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ with τ = t/T; ṡ = s'(τ)/T, s̈ = s''(τ)/T². Clamped: (0, 0, 0) for
    t ≤ 0 and (1, 0, 0) for t ≥ T.
    """
    t = check_scalar(t, "t")
    T = check_positive(T, "T")
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    if t >= T:
        return 1.0, 0.0, 0.0
    tau = t / T
    s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau))
    return s, ds / T, dds / T**2


# --------------------------------------------------------------------------- base class


class Trajectory:
    """A reference x_d(t), ẋ_d(t), ẍ_d(t) in operational space (see the module docstring).

    Attributes:
        dimension: 3 (position [m]) or 6 (pose: [p, roll, pitch, yaw], velocities [ṗ, ω_W]).
        duration: T [s]; the reference is at rest at t ≤ 0 and t ≥ T.
        is_pose: ``dimension == 6``.

    Subclasses implement :meth:`_evaluate` for 0 ≤ t ≤ T.
    """

    dimension: int
    duration: float
    is_pose: bool

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, ẋ, ẍ) at time t [s], each (dimension,); clamped to rest outside [0, T]."""
        t = check_scalar(t, "t")
        if t <= 0.0 or t >= self.duration:
            x, _, _ = self._evaluate(min(max(t, 0.0), self.duration))
            return x, np.zeros(self.dimension), np.zeros(self.dimension)
        return self._evaluate(t)

    def sample(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X, Ẋ, Ẍ) at each of ``times`` [s], each (len(times), dimension)."""
        times = check_array(times, "times", (None,))
        out = [np.zeros((len(times), self.dimension)) for _ in range(3)]
        for i, t in enumerate(times):
            for o, v in zip(out, self.evaluate(t)):
                o[i] = v
        return out[0], out[1], out[2]

    def _evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError


class Hold(Trajectory):
    """A constant reference at ``point`` (3-D position [m] or 6-D pose [m, rad]) for ``duration`` [s]."""

    def __init__(self, point, duration):
        self._point = check_array(point, "point", (None,))
        if len(self._point) not in (3, 6):
            raise TrajectoryError(f"point must have 3 (position) or 6 (pose) entries, got {len(self._point)}")
        self.dimension = len(self._point)
        self.is_pose = self.dimension == 6
        self.duration = check_positive(duration, "duration")

    def _evaluate(self, t):
        return self._point.copy(), np.zeros(self.dimension), np.zeros(self.dimension)
