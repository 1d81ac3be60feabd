"""A robot's operational workspace, estimated: where its (first) operational point can go, and
along which world axes it can move from a pose.

The estimate is kinematic and cheap (no statics): the axis-aligned bounding box of the point over
the start pose and ``samples`` poses drawn uniformly, with a fixed seed, within the joint limits
(an infinite limit is replaced by q_initial ± π for a revolute coordinate, ± 1 m for a prismatic
one). It says how big the robot is, not where its cables can hold it: a trajectory sized from it
(``drake-cable try``: 5 % of its largest side) is small against the robot, and the run's
pre-flight check and tracking tell whether the cables can follow it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_cable.model.robot import CableRobot

__all__ = ["Workspace", "estimate_workspace", "movable_axes"]

#: Stand-ins for infinite joint limits around q_initial [rad], [m].
OPEN_REVOLUTE_RANGE = np.pi
OPEN_PRISMATIC_RANGE = 1.0


@dataclass(frozen=True)
class Workspace:
    """Bounding box of the operational point, world frame [m].

    Attributes:
        lower, upper: (3,) corners. samples: how many poses were drawn (plus the start pose).
    """

    lower: np.ndarray
    upper: np.ndarray
    samples: int

    @property
    def extent(self) -> np.ndarray:
        """(3,) side lengths [m]."""
        return self.upper - self.lower

    @property
    def size(self) -> float:
        """The largest side [m]."""
        return float(np.max(self.extent))

    @property
    def centre(self) -> np.ndarray:
        """(3,) the box's centre [m]."""
        return 0.5 * (self.lower + self.upper)


def sampling_limits(robot: CableRobot) -> tuple[np.ndarray, np.ndarray]:
    """(low, high): the joint limits, infinite ones replaced as the module docstring says."""
    revolute = np.asarray(robot.kinematic_tree.revolute, dtype=bool)
    span = np.where(revolute, OPEN_REVOLUTE_RANGE, OPEN_PRISMATIC_RANGE)
    low = np.where(np.isfinite(robot.q_min), robot.q_min, robot.q_initial - span)
    high = np.where(np.isfinite(robot.q_max), robot.q_max, robot.q_initial + span)
    return low, high


def estimate_workspace(robot: CableRobot, samples: int = 200, seed: int = 0) -> Workspace:
    """The bounding box of the first operational point over q_initial and ``samples`` seeded
    uniform poses within the joint limits (module docstring)."""
    low, high = sampling_limits(robot)
    rng = np.random.default_rng(seed)
    points = [robot.operational_point(robot.q_initial)]
    for _ in range(samples):
        points.append(robot.operational_point(rng.uniform(low, high)))
    points = np.array(points)
    return Workspace(points.min(axis=0), points.max(axis=0), samples)


def movable_axes(robot: CableRobot, q, threshold: float = 0.05) -> np.ndarray:
    """(k,) the world axes (0 x, 1 y, 2 z) along which the first operational point can move at
    q: those whose row of its translational Jacobian has a norm of at least ``threshold`` times
    the largest row's (a straight arm cannot move along itself, a planar robot off its plane)."""
    space = robot.operational_space
    point = space.spec.points[0] if space.spec.points else None
    if point is None:
        return np.zeros(0, dtype=int)
    robot.set_state(np.asarray(q, dtype=float))
    J = robot.body_point_jacobian(point.body, point.offset)[0]
    norms = np.linalg.norm(J, axis=1)
    if not norms.max() > 0.0:
        return np.zeros(0, dtype=int)
    return np.flatnonzero(norms >= threshold * norms.max())
