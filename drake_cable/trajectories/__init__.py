"""Operational-space reference trajectories x_d(t), ẋ_d(t), ẍ_d(t) (TCST 2023, the experiments'
shapes; every formula is written down in ``docs/trajectories.md``): the base and time scaling
(:mod:`~drake_cable.trajectories.base`), way points (:mod:`~drake_cable.trajectories.waypoints`),
closed paths (:mod:`~drake_cable.trajectories.paths`), poses (:mod:`~drake_cable.trajectories.pose`),
any operational space (:mod:`~drake_cable.trajectories.operational`)
and a scenario's reference (:mod:`~drake_cable.trajectories.reference`)."""

from drake_cable.trajectories.base import Hold, Trajectory, parse_plane, quintic_time_scaling
from drake_cable.trajectories.operational import AxesTrajectory, StackedTrajectory, operational_trajectory
from drake_cable.trajectories.paths import (
    CylinderSineWave,
    Path,
    PathTrajectory,
    Rose,
    SphericalHelix,
    Toroidal,
)
from drake_cable.trajectories.pose import OrientationPath, PoseTrajectory, rotation_to_rpy, rpy_to_rotation
from drake_cable.trajectories.reference import make_trajectory
from drake_cable.trajectories.waypoints import QuinticWaypoints, rectangular_trajectory, star_trajectory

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
    "make_trajectory",
    "operational_trajectory",
    "parse_plane",
    "quintic_time_scaling",
    "rectangular_trajectory",
    "rotation_to_rpy",
    "rpy_to_rotation",
    "star_trajectory",
]
