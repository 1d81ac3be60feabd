"""Closed paths traced once with the quintic time scaling: rose, cylinder sine wave, spherical
helix, toroid (docs/trajectories.md)."""

from __future__ import annotations

import math

import numpy as np

from drake_cable.errors import TrajectoryError
from drake_cable.trajectories.base import (
    TWO_PI,
    Trajectory,
    check_array,
    check_count,
    check_non_negative,
    check_positive,
    check_scalar,
    parse_plane,
    quintic_time_scaling,
)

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
        sigma = check_scalar(sigma, "sigma")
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
        self.amplitude = check_positive(amplitude, "amplitude")
        self.petals = check_count(petals, "petals")

    def _local(self, sigma):
        A, k, phi = self.amplitude, self.petals, TWO_PI * sigma
        c, s = math.cos(phi), math.sin(phi)
        g, dg = A * math.sin(k * phi), A * k * math.cos(k * phi)  # radius and d/dφ
        # ρ̂ = (c, s), t̂ = dρ̂/dφ = (−s, c), dt̂/dφ = −ρ̂; derivatives in φ, then × 2π per d/dσ.
        x = (g * c, g * s, 0.0)
        dx = (dg * c - g * s, dg * s + g * c, 0.0)
        a, b = -(k * k + 1.0) * g, 2.0 * dg  # d²c/dφ² = a ρ̂ + b t̂
        ddx = (a * c - b * s, a * s + b * c, 0.0)
        return _scale_derivatives(x, dx, ddx, TWO_PI)


class CylinderSineWave(_PlanarPath):
    """A circle in the plane with a sine wave along its normal, as on a cylinder:
    c = R(cos φ − 1)u + R sin φ w + h sin(kφ) n, φ = 2πσ (the circle's centre is start − R u).

    Args:
        radius: R > 0 [m]. height: h ≥ 0 [m], the wave's amplitude. waves: k (positive integer).
        plane: plane string (default ``"xy"``).
    """

    def __init__(self, radius=0.2, height=0.05, waves=4, plane="xy"):
        super().__init__(plane)
        self.radius = check_positive(radius, "radius")
        self.height = check_non_negative(height, "height")
        self.waves = check_count(waves, "waves")

    def _local(self, sigma):
        R, h, k, phi = self.radius, self.height, self.waves, TWO_PI * sigma
        c, s, ck, sk = math.cos(phi), math.sin(phi), math.cos(k * phi), math.sin(k * phi)
        x = (R * (c - 1.0), R * s, h * sk)
        dx = (-R * s, R * c, h * k * ck)
        ddx = (-R * c, -R * s, -h * k * k * sk)
        return _scale_derivatives(x, dx, ddx, TWO_PI)


class SphericalHelix(_PlanarPath):
    """A helix on a sphere (an ellipsoid if R ≠ H/2) from its bottom pole to its top pole:
    ψ = πσ, θ = 2πNσ, c = R sin ψ (cos θ u + sin θ w) + (H/2)(1 − cos ψ) n.

    Args:
        radius: R > 0 [m], the equator's radius. height: H > 0 [m], pole to pole.
        turns: N > 0, turns about n. plane: plane string (default ``"xy"``).
    """

    def __init__(self, radius=0.1, height=0.2, turns=4, plane="xy"):
        super().__init__(plane)
        self.radius = check_positive(radius, "radius")
        self.height = check_positive(height, "height")
        self.turns = check_positive(turns, "turns")

    def _local(self, sigma):
        R, h, om = self.radius, 0.5 * self.height, TWO_PI * self.turns  # om = dθ/dσ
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
        self.major_radius = check_positive(major_radius, "major_radius")
        self.minor_radius = check_non_negative(minor_radius, "minor_radius")
        self.windings = check_count(windings, "windings")

    def _local(self, sigma):
        R, r, N, phi = self.major_radius, self.minor_radius, self.windings, TWO_PI * sigma
        c, s, cn, sn = math.cos(phi), math.sin(phi), math.cos(N * phi), math.sin(N * phi)
        q, dq, ddq = R + r * cn, -r * N * sn, -r * N * N * cn  # radius from the axis and d/dφ
        x = (q * c - (R + r), q * s, r * sn)
        dx = (dq * c - q * s, dq * s + q * c, r * N * cn)
        a, b = ddq - q, 2.0 * dq  # d²(q ρ̂)/dφ² = a ρ̂ + b t̂
        ddx = (a * c - b * s, a * s + b * c, -r * N * N * sn)
        return _scale_derivatives(x, dx, ddx, TWO_PI)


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
        self.start = check_array(start, "start", (3,))
        self.duration = check_positive(duration, "duration")
        self.dimension = 3
        self.is_pose = False

    def _evaluate(self, t):
        s, ds, dds = quintic_time_scaling(t, self.duration)
        c, dc, ddc = self.path.offset(s)
        return self.start + c, dc * ds, ddc * ds * ds + dc * dds
