"""The reference of any operational space from one 3-D position path: some world axes of a point,
several points stacked, angle rows (docs/trajectories.md).

Every point follows the same position path, offset from its own start, and the angle rows follow
the orientation path (their velocity rows are ω_W's components about the angles' world axes:
roll x, pitch y, yaw z).
"""

from __future__ import annotations

import numpy as np

from drake_cable.errors import TrajectoryError
from drake_cable.trajectories.base import Trajectory, check_array
from drake_cable.trajectories.pose import OrientationReference, PoseTrajectory, rotation_to_rpy

__all__ = ["AxesTrajectory", "StackedTrajectory", "operational_trajectory"]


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
        self.starts = check_array(starts, "starts", (None, 3)) if len(rows) else np.zeros((0, 3))
        self.rows = [np.asarray(r, dtype=int) for r in rows]
        if len(self.rows) != len(self.starts):
            raise TrajectoryError(f"need one start per point, got {len(self.starts)} for {len(self.rows)}")
        self.angles = np.asarray(angles, dtype=int)
        if len(self.angles) and not isinstance(orientation, OrientationReference):
            raise TrajectoryError("angle rows need an OrientationReference (e.g. an OrientationPath)")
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
            R, w, dw = self.orientation.at(t, self.duration)
            x.append(rotation_to_rpy(R)[self.angles])
            xd.append(w[self.angles])
            xdd.append(dw[self.angles])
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
        orientation: the :class:`OrientationReference` of the angle rows (None without angles).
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
