"""A user's own trajectory: poses given at times, as way points or as a CSV file
(docs/trajectories.md, "Your own trajectories").

* **Way points** (``shape: waypoints``): offsets from the start, rest-to-rest quintic segments
  (:class:`~drake_cable.trajectories.waypoints.QuinticWaypoints`, CASPR's quintic spline).
* **Samples** (``shape: csv``): a table of t, x, y, z and optionally roll, pitch, yaw,
  interpolated by a cubic spline with continuous second derivative and zero velocity at both ends
  (Drake's ``PiecewisePolynomial.CubicWithContinuousSecondDerivatives``), so a dense recording
  is followed smoothly without stopping at every sample.

Positions are world offsets from the start x0 (``frame: start``) or world positions
(``frame: world``, the first must be x0: a run starts where the robot is). Angles are roll,
pitch, yaw [rad] of R = Rz(yaw)·Ry(pitch)·Rx(roll): with ``frame: start`` the desired orientation
is R_d(t) = R(ρ(t))·R0 (a world-axes rotation of the start orientation R0, ρ(0) = 0), with
``frame: world`` R_d(t) = R(ρ(t)) (ρ(0) must give R0). Either way the reference's angular rows
are the world angular velocity ω_W = E(ρ) ρ̇ and acceleration ω̇_W = E(ρ) ρ̈ + Ė ρ̇, with
E(ρ) = [Rz(y)Ry(p) x̂, Rz(y) ŷ, ẑ] (ρ = (r, p, y)).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from drake_cable import rotations
from drake_cable.errors import TrajectoryError
from drake_cable.trajectories.base import Trajectory, check_array, quintic_time_scaling
from drake_cable.trajectories.pose import OrientationReference

__all__ = [
    "CSV_COLUMNS",
    "SampledOrientation",
    "SplineTrajectory",
    "angular_velocity_map",
    "read_pose_csv",
]

#: The CSV's columns: time, position, and optionally the three angles.
CSV_COLUMNS = ("t", "x", "y", "z", "roll", "pitch", "yaw")
#: How far (m, rad) the first sample of a ``frame: world`` table may be from the start.
START_TOLERANCE = 1e-3
_MAX_ROWS = 1_000_000


def angular_velocity_map(rpy, rpy_dot) -> tuple[np.ndarray, np.ndarray]:
    """(E, Ė ρ̇): ω_W = E(ρ) ρ̇ for R = Rz(y)·Ry(p)·Rx(r), and the term Ė ρ̇ of ω̇_W = E ρ̈ + Ė ρ̇."""
    _, p, y = (float(a) for a in rpy)
    dr, dp, dy = (float(a) for a in rpy_dot)
    cp, sp, cy, sy = math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    e_r = np.array([cy * cp, sy * cp, -sp])  # Rz Ry x̂
    e_p = np.array([-sy, cy, 0.0])  # Rz ŷ
    e_y = np.array([0.0, 0.0, 1.0])
    E = np.column_stack([e_r, e_p, e_y])
    # d(e_r)/dt = (ẏ ẑ + ṗ e_p) × e_r, d(e_p)/dt = ẏ ẑ × e_p
    de_r = np.cross(dy * e_y + dp * e_p, e_r)
    de_p = np.cross(dy * e_y, e_p)
    return E, de_r * dr + de_p * dp


class SplineTrajectory(Trajectory):
    """x(t) through samples x_i at times t_i: a cubic spline with continuous second derivative
    and ẋ = 0 at both ends (Drake's ``CubicWithContinuousSecondDerivatives``).

    Args:
        times: (K,) t_0 = 0 < t_1 < … [s], K ≥ 2. values: (K, k) the samples.
    """

    def __init__(self, times, values):
        self.times = check_array(times, "times", (None,))
        values = check_array(values, "values", (len(self.times), None))
        if len(self.times) < 2:
            raise TrajectoryError(f"times must hold at least 2 samples, got {len(self.times)}")
        if self.times[0] != 0.0 or np.any(np.diff(self.times) <= 0.0):
            raise TrajectoryError("times must start at 0 and increase strictly")
        k = values.shape[1]
        self._pp = PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
            self.times, values.T, np.zeros(k), np.zeros(k)
        )
        self.values = values
        self.dimension = k
        self.duration = float(self.times[-1])
        self.is_pose = False

    def _evaluate(self, t):
        pp = self._pp
        return pp.value(t)[:, 0], pp.EvalDerivative(t, 1)[:, 0], pp.EvalDerivative(t, 2)[:, 0]


class SampledOrientation(OrientationReference):
    """R_d(t) = R(ρ(t))·R_pre from an angle trajectory ρ(t) (roll, pitch, yaw; any
    :class:`Trajectory` of dimension 3, its own timing: the ``duration`` of :meth:`at` is ignored).

    Args:
        angles: ρ(t). R_pre: (3, 3) applied on the right (R0 for ``frame: start``, else I).
    """

    def __init__(self, angles: Trajectory, R_pre=None):
        if not isinstance(angles, Trajectory) or angles.dimension != 3:
            raise TrajectoryError("angles must be a 3-D Trajectory (roll, pitch, yaw)")
        self.angles = angles
        self.R_pre = np.eye(3) if R_pre is None else check_array(R_pre, "R_pre", (3, 3))

    def at(self, t, duration):
        rho, drho, ddrho = self.angles.evaluate(t)
        E, Edot_rho = angular_velocity_map(rho, drho)
        return rotations.rpy_to_rotation(rho) @ self.R_pre, E @ drho, E @ ddrho + Edot_rho


class QuinticAngles(Trajectory):
    """Rest-to-rest quintic between angle way points ρ_k at cumulative ``times`` (as the
    position way points), dimension 3."""

    def __init__(self, times, angles):
        self.times = check_array(times, "times", (None,))
        self.points = check_array(angles, "angles", (len(self.times), 3))
        self.dimension = 3
        self.duration = float(self.times[-1])
        self.is_pose = False

    def _evaluate(self, t):
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        k = min(max(k, 0), len(self.times) - 2)
        s, ds, dds = quintic_time_scaling(t - self.times[k], self.times[k + 1] - self.times[k])
        delta = self.points[k + 1] - self.points[k]
        return self.points[k] + s * delta, ds * delta, dds * delta


def read_pose_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(times (K,), positions (K, 3), angles (K, 3) or None) from a CSV with a header row naming
    ``t, x, y, z`` and optionally ``roll, pitch, yaw`` (any order, no other columns). Raises
    :class:`TrajectoryError` ``FILE: row N: ...`` for a bad file."""
    path = Path(path)
    try:
        with path.open(newline="") as handle:
            rows = list(csv.reader(handle))
    except OSError as exc:
        raise TrajectoryError(f"{path}: cannot read the CSV file ({exc.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise TrajectoryError(f"{path}: not a text CSV file ({exc})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise TrajectoryError(f"{path}: empty; expected a header row t,x,y,z[,roll,pitch,yaw] and samples")
    header = [cell.strip() for cell in rows[0]]
    unknown = [c for c in header if c not in CSV_COLUMNS]
    if unknown or len(set(header)) != len(header):
        raise TrajectoryError(
            f"{path}: row 1: the header must name t, x, y, z and optionally roll, pitch, yaw once each, got {header}"
        )
    angles = [c for c in CSV_COLUMNS[4:] if c in header]
    missing = [c for c in CSV_COLUMNS[:4] if c not in header]
    if missing or angles not in ([], list(CSV_COLUMNS[4:])):
        raise TrajectoryError(
            f"{path}: row 1: missing column(s) {missing + [c for c in CSV_COLUMNS[4:] if angles and c not in angles]}"
            " (t, x, y, z are needed; roll, pitch, yaw all or none)"
        )
    if len(rows) - 1 > _MAX_ROWS:
        raise TrajectoryError(f"{path}: more than {_MAX_ROWS} samples")
    order = [header.index(c) for c in CSV_COLUMNS[: 4 + len(angles)]]
    data = np.empty((len(rows) - 1, len(order)))
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise TrajectoryError(f"{path}: row {i}: expected {len(header)} values, got {len(row)}")
        try:
            data[i - 2] = [float(row[j]) for j in order]
        except ValueError:
            raise TrajectoryError(f"{path}: row {i}: values must be numbers, got {row}") from None
        if not np.all(np.isfinite(data[i - 2])):
            raise TrajectoryError(f"{path}: row {i}: values must be finite, got {row}")
    if len(data) < 2:
        raise TrajectoryError(f"{path}: needs at least 2 samples, got {len(data)}")
    t = data[:, 0]
    if t[0] != 0.0:
        raise TrajectoryError(f"{path}: row 2: the first time must be 0, got {t[0]:g}")
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if len(bad):
        raise TrajectoryError(
            f"{path}: row {bad[0] + 3}: times must increase strictly ({t[bad[0]]:g} then {t[bad[0] + 1]:g})"
        )
    return t, data[:, 1:4], (data[:, 4:7] if angles else None)
