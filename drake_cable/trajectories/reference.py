"""The reference trajectory of a scenario: a :class:`~drake_cable.config.trajectory.TrajectoryConfig`
and a robot → a :class:`~drake_cable.trajectories.base.Trajectory` that starts at the robot's
x0 = s2(q0), with the dimension of its operational space."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_cable import rotations
from drake_cable.config.trajectory import TrajectoryConfig
from drake_cable.errors import ScenarioError, TrajectoryError
from drake_cable.trajectories.base import Hold, Trajectory
from drake_cable.trajectories.operational import operational_trajectory
from drake_cable.trajectories.paths import CylinderSineWave, PathTrajectory, Rose, SphericalHelix, Toroidal
from drake_cable.trajectories.pose import OrientationPath
from drake_cable.trajectories.samples import (
    START_TOLERANCE,
    QuinticAngles,
    SampledOrientation,
    SplineTrajectory,
    read_pose_csv,
)
from drake_cable.trajectories.waypoints import QuinticWaypoints, rectangular_trajectory, star_trajectory

__all__ = ["make_trajectory"]


def _kwargs(config: TrajectoryConfig, names: tuple[str, ...]) -> dict:
    return {k: getattr(config, k) for k in names if getattr(config, k) is not None}


def _user_samples(config: TrajectoryConfig, start, R0, base_dir):
    """(position trajectory, angle trajectory or None, R_pre) of ``waypoints`` or ``csv``
    (:mod:`~drake_cable.trajectories.samples`); positions absolute, angles as given."""
    world = config.frame == "world"
    if config.shape == "waypoints":
        if not config.points or not config.segment_durations:
            raise TrajectoryError("waypoints need 'points' (after the start) and 'segment_durations'")
        rows = np.asarray(config.points, dtype=float)
        where = "the way points"
        first = np.concatenate([start, rotations.rotation_to_rpy(R0)]) if world else np.zeros(6)
        rows = np.vstack([first[: rows.shape[1]], rows])
        positions = rows[:, :3] if world else start + rows[:, :3]
        position = QuinticWaypoints(positions, config.segment_durations)
        angles = QuinticAngles(position.times, rows[:, 3:]) if rows.shape[1] == 6 else None
    else:
        path = Path(config.file)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        times, values, angle_rows = read_pose_csv(path)
        where = str(path)
        first = values[0] - (start if world else 0.0)
        if np.max(np.abs(first)) > START_TOLERANCE:
            what = f"the start x0 = {np.round(start, 6).tolist()}" if world else "0 (offsets from the start)"
            raise TrajectoryError(
                f"{path}: row 2: the first position must be {what} within {START_TOLERANCE:g} m, got "
                f"{values[0].tolist()} (a run starts where the robot is)"
            )
        positions = values if world else start + values
        positions[0] = start
        position = SplineTrajectory(times, positions)
        angles = None
        if angle_rows is not None:
            R_first = rotations.rpy_to_rotation(angle_rows[0]) @ (np.eye(3) if world else R0)
            if np.linalg.norm(rotations.rotation_error(R_first, R0)) > START_TOLERANCE:
                raise TrajectoryError(
                    f"{path}: row 2: the first roll, pitch, yaw must give the start orientation "
                    f"(rpy {np.round(rotations.rotation_to_rpy(R0), 6).tolist()} in world"
                    f"{'' if world else ', i.e. 0 0 0 with frame start'}), got {angle_rows[0].tolist()}"
                )
            angles = SplineTrajectory(times, angle_rows)
    if abs(position.duration - config.duration) > 1e-9:
        raise TrajectoryError(
            f"duration {config.duration:g} s, but {where} last {position.duration:g} s: set "
            f"trajectory.duration: {position.duration:g} (a run may be shortened with duration or --duration)"
        )
    return position, angles, (np.eye(3) if world else R0)


def make_trajectory(config: TrajectoryConfig, robot, q0: np.ndarray, base_dir=None) -> Trajectory:
    """The reference trajectory of a scenario, starting at x0 = s2(q0) of ``robot`` (a
    :class:`~drake_cable.model.robot.CableRobot`); ``base_dir``: where a relative ``file`` (csv)
    is looked up (the scenario file's folder). Raises :class:`ScenarioError` naming the shape."""
    start = robot.operational_point(q0)
    shape = config.shape
    given = config.plane if config.plane_vectors is None else config.plane_vectors
    plane = {} if given is None else {"plane": given}
    T = config.duration
    space = robot.operational_space
    try:
        R0 = None
        if space.has_orientation:
            R0 = robot.tick_terms(q0, np.zeros(robot.n), link_segments=False).R
        angles = None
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
        elif shape in ("waypoints", "csv"):
            position, angles, R_pre = _user_samples(config, start, np.eye(3) if R0 is None else R0, base_dir)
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
                "circle": lambda: CylinderSineWave(
                    **_kwargs(config, ("radius",)), height=0.0, waves=1, **plane
                ),
                "toroidal": lambda: Toroidal(
                    **_kwargs(config, ("major_radius", "minor_radius", "windings")), **plane
                ),
            }[shape]()
            position = PathTrajectory(path, start, T)
        orientation = None
        if angles is not None and not space.has_orientation:
            raise TrajectoryError(
                f"{robot.name}'s operational space ({', '.join(space.labels)}) has no orientation rows: "
                "give positions only (no roll, pitch, yaw)"
            )
        if space.has_orientation:
            if angles is not None:
                orientation = SampledOrientation(angles, R_pre)
            else:
                o = config.orientation
                orientation = OrientationPath(R0, o.axis, o.amplitude, o.cycles)
        starts = robot.operational_points(q0)
        return operational_trajectory(position, starts, space.point_rows, orientation, space.orientation_axes)
    except (TrajectoryError, TypeError) as exc:
        raise ScenarioError(f"trajectory ({shape}): {exc}") from None
