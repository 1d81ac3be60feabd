"""Way-point trajectories: quintic rest-to-rest segments through points, the star and the
rectangle (docs/trajectories.md)."""

from __future__ import annotations

import numpy as np

from drake_cable.errors import TrajectoryError
from drake_cable.trajectories.base import (
    BMARM_STAR_DURATIONS,
    BMARM_STAR_VERTICES,
    Trajectory,
    check_array,
    check_positive,
    parse_plane,
    quintic_time_scaling,
)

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
        self.points = check_array(points, "points", (None, 3))
        if len(self.points) < 2:
            raise TrajectoryError(f"points must hold at least 2 way points, got {len(self.points)}")
        self.segment_durations = check_array(segment_durations, "segment_durations", (len(self.points) - 1,))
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
    start = check_array(start, "start", (3,))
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
    vertices = check_array(BMARM_STAR_VERTICES if vertices is None else vertices, "vertices", (None, 2))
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
    scale = check_positive(scale, "scale")
    return QuinticWaypoints(_plane_points(start, plane, scale * vertices), segment_durations)


def rectangular_trajectory(start, width, height, duration, plane="xy") -> QuinticWaypoints:
    """A rectangle (0,0) → (W,0) → (W,H) → (0,H) → (0,0) in ``plane`` (u, w) from ``start`` [m].

    Each side's duration is proportional to its length; they sum to ``duration`` [s].
    """
    W = check_positive(width, "width")
    H = check_positive(height, "height")
    T = check_positive(duration, "duration")
    sides = np.array([W, H, W, H])
    corners = [(0.0, 0.0), (W, 0.0), (W, H), (0.0, H), (0.0, 0.0)]
    return QuinticWaypoints(_plane_points(start, plane, corners), T * sides / sides.sum())
