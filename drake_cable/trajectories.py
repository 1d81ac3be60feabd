"""Operational-space reference trajectories x_d(t), ẋ_d(t), ẍ_d(t) (TCST 2023, the experiments' shapes).

Conventions (every formula is written down in ``docs/trajectories.md``):

* Position trajectories have dimension 3: world x, y, z [m], velocities [m/s], accelerations
  [m/s²].
* Pose trajectories have dimension 6: x = [p (3), roll, pitch, yaw] [m, rad] with
  R = Rz(yaw)·Ry(pitch)·Rx(roll) (Drake's RollPitchYaw), but the velocity and acceleration are
  [ṗ, ω_W] and [p̈, ω̇_W]: ω_W is the world-frame angular velocity [rad/s], not the angle rates,
  as the angular rows of the operational Jacobian are.
* Any other operational space (some axes, several points, some or only angles) gets its
  reference from :func:`operational_trajectory`: every point follows the same position path,
  offset from its own start, and the angle rows follow the orientation path (their velocity
  rows are ω_W's components about the angles' world axes: roll x, pitch y, yaw z).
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
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_cable import rotations
from drake_cable.errors import TrajectoryError

__all__ = [
    "AxesTrajectory",
    "CylinderSineWave",
    "Hold",
    "OrientationPath",
    "Path",
    "PathTrajectory",
    "PoseTrajectory",
    "QuinticWaypoints",
    "Rose",
    "SphericalHelix",
    "StackedTrajectory",
    "Toroidal",
    "Trajectory",
    "TrajectorySource",
    "parse_plane",
    "quintic_time_scaling",
    "rectangular_trajectory",
    "rotation_to_rpy",
    "rpy_to_rotation",
    "operational_trajectory",
    "star_trajectory",
]

_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}
_TWO_PI = 2.0 * math.pi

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


def _scalar(value, name: str) -> float:
    """``value`` as a finite float, else TrajectoryError naming ``name``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise TrajectoryError(f"{name} must be finite, got {x}")
    return x


def _positive(value, name: str) -> float:
    x = _scalar(value, name)
    if x <= 0.0:
        raise TrajectoryError(f"{name} must be > 0, got {x}")
    return x


def _non_negative(value, name: str) -> float:
    x = _scalar(value, name)
    if x < 0.0:
        raise TrajectoryError(f"{name} must be >= 0, got {x}")
    return x


def _count(value, name: str) -> int:
    """A positive integer (so that the path closes), else TrajectoryError."""
    x = _positive(value, name)
    if x != round(x):
        raise TrajectoryError(f"{name} must be a positive integer, got {x}")
    return int(round(x))


def _array(value, name: str, shape: tuple) -> np.ndarray:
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
    """World unit vectors (u, w, n = u × w) of a plane string such as ``"xz"`` (n = −ŷ)."""
    if not isinstance(plane, str) or len(plane) != 2 or plane[0] == plane[1] or not set(plane) <= set("xyz"):
        raise TrajectoryError(
            f"plane must be two distinct letters of 'x', 'y', 'z' (e.g. 'xz'), got {plane!r}"
        )
    u, w = _AXES[plane[0]], _AXES[plane[1]]
    return u.copy(), w.copy(), np.cross(u, w)


# --------------------------------------------------------------------------- time scaling


def quintic_time_scaling(t, T) -> tuple[float, float, float]:
    """Rest-to-rest quintic (s, ṡ [1/s], s̈ [1/s²]) at time t [s] of a motion lasting T [s].

    s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ with τ = t/T; ṡ = s'(τ)/T, s̈ = s''(τ)/T². Clamped: (0, 0, 0) for
    t ≤ 0 and (1, 0, 0) for t ≥ T.
    """
    t = _scalar(t, "t")
    T = _positive(T, "T")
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
        t = _scalar(t, "t")
        if t <= 0.0 or t >= self.duration:
            x, _, _ = self._evaluate(min(max(t, 0.0), self.duration))
            return x, np.zeros(self.dimension), np.zeros(self.dimension)
        return self._evaluate(t)

    def sample(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X, Ẋ, Ẍ) at each of ``times`` [s], each (len(times), dimension)."""
        times = _array(times, "times", (None,))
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
        self._point = _array(point, "point", (None,))
        if len(self._point) not in (3, 6):
            raise TrajectoryError(f"point must have 3 (position) or 6 (pose) entries, got {len(self._point)}")
        self.dimension = len(self._point)
        self.is_pose = self.dimension == 6
        self.duration = _positive(duration, "duration")

    def _evaluate(self, t):
        return self._point.copy(), np.zeros(self.dimension), np.zeros(self.dimension)


# --------------------------------------------------------------------------- way points


class QuinticWaypoints(Trajectory):
    """Rest-to-rest quintic between consecutive way points, each coordinate independently (CASPR's
    quintic_spline_trajectory with zero way-point velocities/accelerations).

    On segment k, t_k ≤ t ≤ t_{k+1}: x(t) = p_k + (p_{k+1} − p_k)·s(t − t_k; d_k).

    Args:
        points: (K, 3) absolute world positions [m], K ≥ 2.
        segment_durations: (K−1,) durations d_k > 0 [s].

    Attributes:
        times: (K,) cumulative way-point times t_k [s], t_0 = 0.
    """

    def __init__(self, points, segment_durations):
        self.points = _array(points, "points", (None, 3))
        if len(self.points) < 2:
            raise TrajectoryError(f"points must hold at least 2 way points, got {len(self.points)}")
        self.segment_durations = _array(segment_durations, "segment_durations", (len(self.points) - 1,))
        if np.any(self.segment_durations <= 0.0):
            raise TrajectoryError(f"segment_durations must all be > 0, got {self.segment_durations.tolist()}")
        self.times = np.concatenate([[0.0], np.cumsum(self.segment_durations)])
        self.dimension = 3
        self.is_pose = False
        self.duration = float(self.times[-1])

    def _evaluate(self, t):
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        k = min(max(k, 0), len(self.segment_durations) - 1)
        s, ds, dds = quintic_time_scaling(t - self.times[k], self.segment_durations[k])
        delta = self.points[k + 1] - self.points[k]
        return self.points[k] + s * delta, ds * delta, dds * delta


def _plane_points(start, plane, vertices) -> np.ndarray:
    """Absolute points start + v_u·u + v_w·w of (K, 2) plane-coordinate offsets [m]."""
    start = _array(start, "start", (3,))
    u, w, _ = parse_plane(plane)
    return np.array([start + a * u + b * w for a, b in vertices])


def star_trajectory(start, plane="xz", vertices=None, segment_durations=None, scale=1.0) -> QuinticWaypoints:
    """A star drawn through way points in ``plane`` from ``start`` (world, [m]); the BMArm star by default.

    Args:
        start: (3,) world start point [m].
        plane: plane string (default ``"xz"``: u = x̂, w = ẑ).
        vertices: (K, 2) offsets (u, w) from ``start`` [m], the first (0, 0). Default: CASPR's
            BMArm ``star_m`` (0,0) → (0.075,0) → (−0.046,−0.088) → (0,0.054) → (0.046,−0.088)
            → (−0.075,0) → (0,0) (TCST 2023, BMArm experiment).
        segment_durations: (K−1,) [s]; default 0.5, 1, 1, 1, 1, 0.5 (5 s), which needs K = 7.
        scale: > 0, multiplies the vertices.
    """
    vertices = _array(BMARM_STAR_VERTICES if vertices is None else vertices, "vertices", (None, 2))
    if len(vertices) < 2:
        raise TrajectoryError(f"vertices must hold at least 2 points, got {len(vertices)}")
    if np.any(vertices[0] != 0.0):
        raise TrajectoryError(f"vertices[0] must be (0, 0) (offsets from start), got {vertices[0].tolist()}")
    if segment_durations is None:
        if len(vertices) != len(BMARM_STAR_VERTICES):
            raise TrajectoryError(
                f"segment_durations must be given for {len(vertices)} vertices "
                f"(the default is for the {len(BMARM_STAR_VERTICES)}-vertex BMArm star)"
            )
        segment_durations = BMARM_STAR_DURATIONS
    scale = _positive(scale, "scale")
    return QuinticWaypoints(_plane_points(start, plane, scale * vertices), segment_durations)


def rectangular_trajectory(start, width, height, duration, plane="xy") -> QuinticWaypoints:
    """A rectangle (0,0) → (W,0) → (W,H) → (0,H) → (0,0) in ``plane`` (u, w) from ``start`` [m].

    Each side's duration is proportional to its length; they sum to ``duration`` [s].
    """
    W = _positive(width, "width")
    H = _positive(height, "height")
    T = _positive(duration, "duration")
    sides = np.array([W, H, W, H])
    corners = [(0.0, 0.0), (W, 0.0), (W, H), (0.0, H), (0.0, 0.0)]
    return QuinticWaypoints(_plane_points(start, plane, corners), T * sides / sides.sum())


# --------------------------------------------------------------------------- paths


class Path:
    """A position path c(σ), σ ∈ [0, 1], as world offsets [m] from the start point, c(0) = 0."""

    def offset(self, sigma) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(c [m], dc/dσ [m], d²c/dσ² [m]) at σ, each (3,) in world axes."""
        raise NotImplementedError


class _PlanarPath(Path):
    """A path built on the world unit axes u, w of a plane string and n = u × w."""

    def __init__(self, plane: str):
        self.plane = plane
        self.u, self.w, self.n = parse_plane(plane)

    def offset(self, sigma):
        sigma = _scalar(sigma, "sigma")
        c, dc, ddc = self._local(sigma)  # coefficients on (u, w, n)
        basis = np.array([self.u, self.w, self.n])
        return np.asarray(c) @ basis, np.asarray(dc) @ basis, np.asarray(ddc) @ basis

    def _local(self, sigma):
        raise NotImplementedError


class Rose(_PlanarPath):
    """Rose curve c = A sin(kφ)(cos φ u + sin φ w), φ = 2πσ; starts and ends at the centre.

    Args:
        amplitude: A > 0 [m], the petals' length.
        petals: the rose's k (positive integer); the curve has 2k petals for even k, k for odd k.
        plane: plane string (default ``"yz"``).
    """

    def __init__(self, amplitude=0.45, petals=2, plane="yz"):
        super().__init__(plane)
        self.amplitude = _positive(amplitude, "amplitude")
        self.petals = _count(petals, "petals")

    def _local(self, sigma):
        A, k, phi = self.amplitude, self.petals, _TWO_PI * sigma
        c, s = math.cos(phi), math.sin(phi)
        g, dg = A * math.sin(k * phi), A * k * math.cos(k * phi)  # radius and d/dφ
        # ρ̂ = (c, s), t̂ = dρ̂/dφ = (−s, c), dt̂/dφ = −ρ̂; derivatives in φ, then × 2π per d/dσ.
        x = (g * c, g * s, 0.0)
        dx = (dg * c - g * s, dg * s + g * c, 0.0)
        a, b = -(k * k + 1.0) * g, 2.0 * dg  # d²c/dφ² = a ρ̂ + b t̂
        ddx = (a * c - b * s, a * s + b * c, 0.0)
        return _scale_derivatives(x, dx, ddx, _TWO_PI)


class CylinderSineWave(_PlanarPath):
    """A circle in the plane with a sine wave along its normal, as on a cylinder:
    c = R(cos φ − 1)u + R sin φ w + h sin(kφ) n, φ = 2πσ (the circle's centre is start − R u).

    Args:
        radius: R > 0 [m]. height: h ≥ 0 [m], the wave's amplitude. waves: k (positive integer).
        plane: plane string (default ``"xy"``).
    """

    def __init__(self, radius=0.2, height=0.05, waves=4, plane="xy"):
        super().__init__(plane)
        self.radius = _positive(radius, "radius")
        self.height = _non_negative(height, "height")
        self.waves = _count(waves, "waves")

    def _local(self, sigma):
        R, h, k, phi = self.radius, self.height, self.waves, _TWO_PI * sigma
        c, s, ck, sk = math.cos(phi), math.sin(phi), math.cos(k * phi), math.sin(k * phi)
        x = (R * (c - 1.0), R * s, h * sk)
        dx = (-R * s, R * c, h * k * ck)
        ddx = (-R * c, -R * s, -h * k * k * sk)
        return _scale_derivatives(x, dx, ddx, _TWO_PI)


class SphericalHelix(_PlanarPath):
    """A helix on a sphere (an ellipsoid if R ≠ H/2) from its bottom pole to its top pole:
    ψ = πσ, θ = 2πNσ, c = R sin ψ (cos θ u + sin θ w) + (H/2)(1 − cos ψ) n.

    Args:
        radius: R > 0 [m], the equator's radius. height: H > 0 [m], pole to pole.
        turns: N > 0, turns about n. plane: plane string (default ``"xy"``).
    """

    def __init__(self, radius=0.1, height=0.2, turns=4, plane="xy"):
        super().__init__(plane)
        self.radius = _positive(radius, "radius")
        self.height = _positive(height, "height")
        self.turns = _positive(turns, "turns")

    def _local(self, sigma):
        R, h, om = self.radius, 0.5 * self.height, _TWO_PI * self.turns  # om = dθ/dσ
        psi, theta = math.pi * sigma, om * sigma
        cp, sp, ct, st = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
        pi = math.pi
        x = (R * sp * ct, R * sp * st, h * (1.0 - cp))
        # dc/dσ = πR cos ψ e + ωR sin ψ t + πh sin ψ n, with e = (ct, st), t = (−st, ct)
        a, b = pi * R * cp, om * R * sp
        dx = (a * ct - b * st, a * st + b * ct, pi * h * sp)
        # d²c/dσ² = −(π² + ω²) R sin ψ e + 2πω R cos ψ t + π² h cos ψ n
        a, b = -(pi * pi + om * om) * R * sp, 2.0 * pi * om * R * cp
        ddx = (a * ct - b * st, a * st + b * ct, pi * pi * h * cp)
        return x, dx, ddx


class Toroidal(_PlanarPath):
    """A toroidal spiral: N windings round a torus whose axis is n, starting on its outer equator:
    ρ̂ = cos φ u + sin φ w, c = (R + r cos(Nφ)) ρ̂ − (R + r) u + r sin(Nφ) n, φ = 2πσ.

    Args:
        major_radius: R > 0 [m]. minor_radius: r ≥ 0 [m]. windings: N (positive integer).
        plane: plane string (default ``"xz"``).
    """

    def __init__(self, major_radius=0.05, minor_radius=0.015, windings=8, plane="xz"):
        super().__init__(plane)
        self.major_radius = _positive(major_radius, "major_radius")
        self.minor_radius = _non_negative(minor_radius, "minor_radius")
        self.windings = _count(windings, "windings")

    def _local(self, sigma):
        R, r, N, phi = self.major_radius, self.minor_radius, self.windings, _TWO_PI * sigma
        c, s, cn, sn = math.cos(phi), math.sin(phi), math.cos(N * phi), math.sin(N * phi)
        q, dq, ddq = R + r * cn, -r * N * sn, -r * N * N * cn  # radius from the axis and d/dφ
        x = (q * c - (R + r), q * s, r * sn)
        dx = (dq * c - q * s, dq * s + q * c, r * N * cn)
        a, b = ddq - q, 2.0 * dq  # d²(q ρ̂)/dφ² = a ρ̂ + b t̂
        ddx = (a * c - b * s, a * s + b * c, -r * N * N * sn)
        return _scale_derivatives(x, dx, ddx, _TWO_PI)


def _scale_derivatives(x, dx, ddx, k):
    """Turn derivatives in φ = kσ into derivatives in σ."""
    return x, tuple(k * v for v in dx), tuple(k * k * v for v in ddx)


class PathTrajectory(Trajectory):
    """x(t) = start + c(σ), σ = s(t/T): ẋ = c'(σ) ṡ, ẍ = c''(σ) ṡ² + c'(σ) s̈ (dimension 3, world, [m]).

    Args:
        path: a :class:`Path`. start: (3,) world start point [m]. duration: T > 0 [s].
    """

    def __init__(self, path: Path, start, duration):
        if not isinstance(path, Path):
            raise TrajectoryError(f"path must be a Path, got {type(path).__name__}")
        self.path = path
        self.start = _array(start, "start", (3,))
        self.duration = _positive(duration, "duration")
        self.dimension = 3
        self.is_pose = False

    def _evaluate(self, t):
        s, ds, dds = quintic_time_scaling(t, self.duration)
        c, dc, ddc = self.path.offset(s)
        return self.start + c, dc * ds, ddc * ds * ds + dc * dds


# --------------------------------------------------------------------------- orientation


def rpy_to_rotation(rpy) -> np.ndarray:
    """R = Rz(yaw)·Ry(pitch)·Rx(roll) (3, 3) of rpy = (roll, pitch, yaw) [rad] (Drake RollPitchYaw)."""
    return rotations.rpy_to_rotation(_array(rpy, "rpy", (3,)))


def rotation_to_rpy(R) -> np.ndarray:
    """(roll, pitch, yaw) [rad] with R = Rz(yaw)·Ry(pitch)·Rx(roll), pitch ∈ [−π/2, π/2].

    At the gimbal lock (√(R11² + R21²) < 1e-6): yaw = 0, roll = atan2(−R23, R22).
    """
    return rotations.rotation_to_rpy(_array(R, "R", (3, 3)))


class OrientationPath:
    """R_d(σ) = Rot_W(axis, φ(σ)) · R0 with φ(σ) = amplitude·sin(2π·cycles·σ); ω_W = axis·φ̇, ω̇_W = axis·φ̈.
    axis is a world unit vector (normalise input; zero → error). amplitude [rad] may be 0 (constant orientation).

    Args:
        R0: (3, 3) start orientation R_WE (a rotation matrix, checked to 1e-6).
        axis: (3,) world rotation axis, normalised here. amplitude: [rad]. cycles: > 0.
    """

    def __init__(self, R0, axis=(0, 0, 1), amplitude=0.0, cycles=1.0):
        R0 = _array(R0, "R0", (3, 3))
        if not np.allclose(R0.T @ R0, np.eye(3), atol=1e-6) or np.linalg.det(R0) < 0.0:
            raise TrajectoryError("R0 must be a rotation matrix (orthonormal, det = +1)")
        axis = _array(axis, "axis", (3,))
        norm = float(np.linalg.norm(axis))
        if norm < 1e-12:
            raise TrajectoryError(f"axis must be non-zero, got {axis.tolist()}")
        self.R0 = R0
        self.axis = axis / norm
        self.amplitude = _scalar(amplitude, "amplitude")
        self.cycles = _positive(cycles, "cycles")

    def angle(self, sigma) -> tuple[float, float, float]:
        """(φ, dφ/dσ, d²φ/dσ²) [rad] at σ."""
        k = _TWO_PI * self.cycles
        a = k * _scalar(sigma, "sigma")
        return (
            self.amplitude * math.sin(a),
            self.amplitude * k * math.cos(a),
            -self.amplitude * k * k * math.sin(a),
        )

    def rotation(self, sigma) -> np.ndarray:
        """R_d(σ) (3, 3)."""
        return rotations.axis_angle_rotation(self.axis, self.angle(sigma)[0]) @ self.R0


class PoseTrajectory(Trajectory):
    """Position from a 3-D trajectory, orientation from an OrientationPath sharing its time scaling:
    σ(t) = s(t/T) with T = position.duration.

    ``evaluate`` returns x = [p, rpy(R_d)], ẋ = [ṗ, ω_W], ẍ = [p̈, ω̇_W] with ω_W = axis·φ'(σ)·ṡ and
    ω̇_W = axis·(φ''(σ)·ṡ² + φ'(σ)·s̈) (world frame, [rad/s], [rad/s²]).
    """

    def __init__(self, position: Trajectory, orientation: OrientationPath):
        if not isinstance(position, Trajectory) or position.dimension != 3:
            raise TrajectoryError("position must be a 3-D Trajectory")
        if not isinstance(orientation, OrientationPath):
            raise TrajectoryError(f"orientation must be an OrientationPath, got {type(orientation).__name__}")
        self.position = position
        self.orientation = orientation
        self.duration = position.duration
        self.dimension = 6
        self.is_pose = True

    def _evaluate(self, t):
        p, dp, ddp = self.position.evaluate(t)
        s, ds, dds = quintic_time_scaling(t, self.duration)
        _, dphi, ddphi = self.orientation.angle(s)
        R = self.orientation.rotation(s)
        axis = self.orientation.axis
        return (
            np.concatenate([p, rotation_to_rpy(R)]),
            np.concatenate([dp, axis * (dphi * ds)]),
            np.concatenate([ddp, axis * (ddphi * ds * ds + dphi * dds)]),
        )


# --------------------------------------------------------------------------- any operational space


class AxesTrajectory(Trajectory):
    """A 3-D position trajectory restricted to some world axes (``rows``, indices 0-2)."""

    def __init__(self, inner: Trajectory, rows):
        if not isinstance(inner, Trajectory) or inner.dimension != 3:
            raise TrajectoryError("inner must be a 3-D Trajectory")
        self.inner = inner
        self.rows = np.asarray(rows, dtype=int)
        self.dimension = len(self.rows)
        self.duration = inner.duration
        self.is_pose = False

    def _evaluate(self, t):
        x, xd, xdd = self.inner.evaluate(t)
        return x[self.rows], xd[self.rows], xdd[self.rows]


class StackedTrajectory(Trajectory):
    """Stacked point rows, then angle rows, for any operational space.

    Point i follows ``position`` offset from its own start: x_i(t) = s_i + (p(t) − p(0)) (the
    first point, whose start is p(0), follows p(t) itself), restricted to its axes ``rows[i]``.
    The angle rows (``angles``: 0 roll, 1 pitch, 2 yaw) are the angles of the orientation path
    R_d(σ), σ = s(t/T) with T = position.duration (as :class:`PoseTrajectory`), with velocity and
    acceleration rows the components of ω_W and ω̇_W about world x, y, z respectively.
    """

    def __init__(self, position: Trajectory, starts, rows, orientation=None, angles=()):
        if not isinstance(position, Trajectory) or position.dimension != 3:
            raise TrajectoryError("position must be a 3-D Trajectory")
        self.position = position
        self.starts = _array(starts, "starts", (None, 3)) if len(rows) else np.zeros((0, 3))
        self.rows = [np.asarray(r, dtype=int) for r in rows]
        if len(self.rows) != len(self.starts):
            raise TrajectoryError(f"need one start per point, got {len(self.starts)} for {len(self.rows)}")
        self.angles = np.asarray(angles, dtype=int)
        if len(self.angles) and not isinstance(orientation, OrientationPath):
            raise TrajectoryError("angle rows need an OrientationPath")
        self.orientation = orientation
        self.duration = position.duration
        self.dimension = sum(len(r) for r in self.rows) + len(self.angles)
        if self.dimension == 0:
            raise TrajectoryError("the operational space has no rows")
        self.is_pose = False

    def _evaluate(self, t):
        x, xd, xdd = [], [], []
        if self.rows:
            p, dp, ddp = self.position.evaluate(t)
            shift = p - self.starts[0]
            for i, rows in enumerate(self.rows):
                x.append((p if i == 0 else self.starts[i] + shift)[rows])
                xd.append(dp[rows])
                xdd.append(ddp[rows])
        if len(self.angles):
            s, ds, dds = quintic_time_scaling(t, self.duration)
            _, dphi, ddphi = self.orientation.angle(s)
            axis = self.orientation.axis
            x.append(rotation_to_rpy(self.orientation.rotation(s))[self.angles])
            xd.append((axis * (dphi * ds))[self.angles])
            xdd.append((axis * (ddphi * ds * ds + dphi * dds))[self.angles])
        return np.concatenate(x), np.concatenate(xd), np.concatenate(xdd)


def operational_trajectory(position: Trajectory, starts, rows, orientation=None, angles=()) -> Trajectory:
    """The reference of an operational space from a 3-D position path (see
    :class:`StackedTrajectory`): ``position`` itself for one point with all axes, an
    :class:`AxesTrajectory` for one point with some axes, a :class:`PoseTrajectory` for a full
    pose, else a :class:`StackedTrajectory`.

    Args:
        position: a 3-D trajectory starting at the first point's start (it also times the
            orientation path).
        starts: (k, 3) world start of each point [m] (k = 0 for an orientation-only space).
        rows: per point, its world axes (indices 0-2).
        orientation: the :class:`OrientationPath` of the angle rows (None without angles).
        angles: the angle rows' angles (0 roll, 1 pitch, 2 yaw).
    """
    rows = [np.asarray(r, dtype=int) for r in rows]
    angles = np.asarray(angles, dtype=int)
    single = len(rows) == 1 and np.array_equal(rows[0], [0, 1, 2])
    if single and len(angles) == 0:
        return position
    if single and np.array_equal(angles, [0, 1, 2]):
        return PoseTrajectory(position, orientation)
    if len(rows) == 1 and len(angles) == 0:
        return AxesTrajectory(position, rows[0])
    return StackedTrajectory(position, starts, rows, orientation, angles)


# --------------------------------------------------------------------------- Drake system


class TrajectorySource(LeafSystem):
    """Output port ``"reference"`` (size 3*dimension) = [x_d; ẋ_d; ẍ_d] at the context time.

    The output depends on time only, so it is cached until the time changes.
    """

    def __init__(self, trajectory: Trajectory):
        super().__init__()
        if not isinstance(trajectory, Trajectory):
            raise TrajectoryError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
        self.trajectory = trajectory
        self._memo: dict[float, np.ndarray] = {}
        self.DeclareVectorOutputPort(
            "reference",
            BasicVector(3 * trajectory.dimension),
            self._calc_reference,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _calc_reference(self, context, output) -> None:
        # The reference is a pure function of time, sampled at the same control ticks in
        # every run: memoise it (repeated rollouts of one diagram then pay nothing).
        t = context.get_time()
        value = self._memo.get(t)
        if value is None:
            value = np.concatenate(self.trajectory.evaluate(t))
            if len(self._memo) < 1_000_000:
                self._memo[t] = value
        output.SetFromVector(value)
