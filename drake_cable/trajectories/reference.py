"""The reference trajectory of a scenario: a :class:`~drake_cable.config.trajectory.TrajectoryConfig`
and a robot → a :class:`~drake_cable.trajectories.base.Trajectory` that starts at the robot's
x0 = s2(q0), with the dimension of its operational space."""

from __future__ import annotations

import numpy as np

from drake_cable.config.trajectory import TrajectoryConfig
from drake_cable.errors import ScenarioError, TrajectoryError
from drake_cable.trajectories.base import Hold, Trajectory
from drake_cable.trajectories.operational import operational_trajectory
from drake_cable.trajectories.paths import CylinderSineWave, PathTrajectory, Rose, SphericalHelix, Toroidal
from drake_cable.trajectories.pose import OrientationPath
from drake_cable.trajectories.waypoints import QuinticWaypoints, rectangular_trajectory, star_trajectory

__all__ = ["make_trajectory"]


def _kwargs(config: TrajectoryConfig, names: tuple[str, ...]) -> dict:
    return {k: getattr(config, k) for k in names if getattr(config, k) is not None}


def make_trajectory(config: TrajectoryConfig, robot, q0: np.ndarray) -> Trajectory:
    """The reference trajectory of a scenario, starting at x0 = s2(q0) of ``robot`` (a
    :class:`~drake_cable.model.robot.CableRobot`). Raises :class:`ScenarioError` naming the shape."""
    start = robot.operational_point(q0)
    shape = config.shape
    plane = {} if config.plane is None else {"plane": config.plane}
    T = config.duration
    try:
        if shape == "star":
            position = star_trajectory(
                start,
                vertices=config.vertices,
                segment_durations=config.segment_durations,
                scale=config.scale,
                **plane,
            )
        elif shape == "rectangular":
            position = rectangular_trajectory(start, config.width, config.height, T, **plane)
        elif shape == "waypoints":
            if not config.points or not config.segment_durations:
                raise TrajectoryError("waypoints need 'points' (offsets from x0) and 'segment_durations'")
            points = start + np.vstack([np.zeros(3), np.asarray(config.points, dtype=float)])
            position = QuinticWaypoints(points, config.segment_durations)
        elif shape == "hold":
            position = Hold(start, T)
        else:
            path = {
                "rose": lambda: Rose(**_kwargs(config, ("amplitude", "petals")), **plane),
                "cylinder_sine": lambda: CylinderSineWave(
                    **_kwargs(config, ("radius", "height", "waves")), **plane
                ),
                "spherical_helix": lambda: SphericalHelix(
                    **_kwargs(config, ("radius", "height", "turns")), **plane
                ),
                "toroidal": lambda: Toroidal(
                    **_kwargs(config, ("major_radius", "minor_radius", "windings")), **plane
                ),
            }[shape]()
            position = PathTrajectory(path, start, T)
        space, orientation = robot.operational_space, None
        if space.has_orientation:
            terms = robot.tick_terms(q0, np.zeros(robot.n), link_segments=False)
            o = config.orientation
            orientation = OrientationPath(terms.R, o.axis, o.amplitude, o.cycles)
        starts = robot.operational_points(q0)
        return operational_trajectory(position, starts, space.point_rows, orientation, space.orientation_axes)
    except (TrajectoryError, TypeError) as exc:
        raise ScenarioError(f"trajectory ({shape}): {exc}") from None
