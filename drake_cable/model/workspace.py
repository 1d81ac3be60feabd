"""A robot's operational workspace, estimated: where its (first) operational point can be held
at rest, and along which world axes it can move from a pose.

**The estimate is of the static (wrench-feasible) workspace**, the poses at which tensions
within the cables' bounds (and the direct actuators within theirs) hold the robot against
gravity at rest: B(q) a = G(q), a_min ≤ a ≤ a_max — the workspace cable robotics normally means
(CASPR's static/wrench-feasible workspace condition), and the same check the run's pre-flight
and ``try``'s static dry run make (:func:`~drake_cable.model.statics.minimum_norm_actuation` is
not None; a pose whose cable geometry is undefined counts as not held). The box is the
axis-aligned bounding box of the operational point over the held poses among: the start pose,
``samples`` poses drawn uniformly with a fixed seed within the joint limits (an infinite limit is
replaced by q_initial ± π for a revolute coordinate, ± 1 m for a prismatic one), and, on the
joint-space segment from q_initial to each of them, the ``steps − 1`` points that divide it into
equal parts. The segment points sample the set more densely near the start pose, where it
matters for a first trajectory and where uniform draws rarely land in a thin set: a 6-DoF
platform's uniform orientations within ± π are almost never held (IPAnema_1: 0 of 200).

It says how big the region is where the cables can hold the robot; whether a path through the
start pose stays inside it is checked per path (``try``'s static dry run).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_cable.model.robot import CableRobot
from drake_cable.model.statics import holding_actuation

__all__ = ["Workspace", "estimate_workspace", "is_statically_held", "movable_axes"]

#: Stand-ins for infinite joint limits around q_initial [rad], [m].
OPEN_REVOLUTE_RANGE = np.pi
OPEN_PRISMATIC_RANGE = 1.0


@dataclass(frozen=True)
class Workspace:
    """Bounding box of the operational point over the held poses, world frame [m].

    Attributes:
        lower, upper: (3,) corners. samples: how many poses were drawn uniformly.
        tried: how many poses were checked (the start, the draws, the segment points).
        held: how many of them tensions within bounds hold at rest (the box's poses).
    """

    lower: np.ndarray
    upper: np.ndarray
    samples: int
    tried: int = 0
    held: int = 0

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


def is_statically_held(robot: CableRobot, q) -> bool:
    """Whether actuation within its bounds holds q at rest (B(q) a = G(q),
    :func:`~drake_cable.model.statics.holding_actuation`); False where the cable geometry
    is undefined at q."""
    return holding_actuation(robot, q) is not None


def sample_poses(robot: CableRobot, samples: int = 200, seed: int = 0, steps: int = 8) -> list[np.ndarray]:
    """The poses the estimate checks, in order: q_initial, then for each of ``samples`` seeded
    uniform draws q within :func:`sampling_limits` the points q_initial + (k/steps)(q −
    q_initial), k = 1 … steps (the draw itself last)."""
    low, high = sampling_limits(robot)
    rng = np.random.default_rng(seed)
    q0 = np.asarray(robot.q_initial, dtype=float)
    poses = [q0.copy()]
    for _ in range(samples):
        q = rng.uniform(low, high)
        poses += [q0 + (k / steps) * (q - q0) for k in range(1, steps + 1)]
    return poses


def estimate_workspace(robot: CableRobot, samples: int = 200, seed: int = 0, steps: int = 8) -> Workspace:
    """The static (wrench-feasible) workspace's bounding box (module docstring): the first
    operational point over the poses of :func:`sample_poses` that :func:`is_statically_held`.
    If none is held (not even the start), the box is the start point alone (size 0)."""
    poses = sample_poses(robot, samples, seed, steps)
    points = [robot.operational_point(q) for q in poses if is_statically_held(robot, q)]
    held = len(points)
    if not points:
        points = [robot.operational_point(robot.q_initial)]
    points = np.array(points)
    return Workspace(points.min(axis=0), points.max(axis=0), samples, len(poses), held)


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
