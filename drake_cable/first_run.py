"""A first run on any model (``drake-cable try MODEL``): a small trajectory sized from the model's
workspace, generic untuned controller settings, the outputs of ``run`` and the editable scenario
file that reproduces it (``drake-cable run DIR/scenario.yaml``).

**The trajectory.** The workspace is estimated kinematically
(:func:`~drake_cable.model.workspace.estimate_workspace`: the bounding box of the operational
point over the start pose and 200 seeded poses within the joint limits). The trajectory's size s
is 5 % of the box's largest side over the point's operational axes. It moves only along the axes
the point can move along at the start pose (:func:`~drake_cable.model.workspace.movable_axes`: a
straight arm cannot move along itself). ``helix``: a spherical helix of 2 turns, radius s/2,
height s, about the movable axis of the smallest workspace extent, rising towards the box's
centre, in the plane of the other two; with fewer than three movable axes it becomes the
``circle``: one turn of radius s/2 in the plane of the two movable axes of the largest extents,
on the side of the box's centre. An orientation-only space turns by 5 % of π about world z; the
orientation rows of a pose are held.

**The controller** (:func:`generic_controller`): bmarm_star's settings (100 Hz, K_p = 200,
K_d = 28, α = 10⁻⁶, β = 0, manipulability on where the robot has cable-driven coordinates) plus
the null-space damping / posture term and the damped pseudo-inverse (docs/choices.md gives the
values and why). The run fails when the tracking error exceeds 10 % of s, so ``success`` means
the robot followed the trajectory within that bound for the whole run.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from drake_cable.closed_loop import build_closed_loop
from drake_cable.errors import DrakeCableError
from drake_cable.model.model_library import bundled_models
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.workspace import Workspace, estimate_workspace, movable_axes
from drake_cable.outputs import write_run
from drake_cable.run_loop import RunResult, simulate
from drake_cable.scenario import load_scenario

__all__ = [
    "GENERIC_CONTROLLER",
    "TRAJECTORIES",
    "TRACKING_GOAL",
    "WORKSPACE_SHARE",
    "FirstRun",
    "TrajectoryPlan",
    "first_run",
    "generic_controller",
    "plan_trajectory",
    "write_first_scenario",
]

#: The shapes ``try`` offers.
TRAJECTORIES = ("helix", "circle")
#: The trajectory's size as a share of the workspace's largest side.
WORKSPACE_SHARE = 0.05
#: The run fails when the tracking error exceeds this share of the trajectory's size.
TRACKING_GOAL = 0.10
#: The generic untuned settings of the controller section (bmarm_star's + the damping term).
GENERIC_CONTROLLER = {
    "rate_hz": 100,
    "kp": [200],
    "kd": [28],
    "manipulability": {"enabled": True, "k1": 1.0},
    "null_space": {"weight": 10.0, "stiffness": 0.2, "damping": 1.8},
    "pseudoinverse_damping": 0.05,
}
_AXES = "xyz"


@dataclass
class TrajectoryPlan:
    """The trajectory ``try`` chose: the scenario's ``trajectory`` section and why.

    Attributes:
        section: the ``trajectory`` mapping of the scenario file.
        size: s [m] (for an orientation-only space: the amplitude [rad]). workspace: the estimate.
        axes: the world axes the point moves along. notes: the choices, for the file's header.
    """

    section: dict
    size: float
    workspace: Workspace
    axes: list[str]
    notes: list[str]


def generic_controller(robot: CableRobot) -> dict:
    """The ``controller`` section of a first run (module docstring)."""
    section = copy.deepcopy(GENERIC_CONTROLLER)
    if robot.m == 0 or len(robot.cable_driven_coordinates) == 0:
        section["manipulability"] = {"enabled": False}
    return section


def _round(x: float) -> float:
    """Six significant digits: what the scenario file says (and the run then uses)."""
    return float(f"{x:.6g}")


def _plane(u: int, w: int) -> str:
    return _AXES[u] + _AXES[w]


def plan_trajectory(robot: CableRobot, shape: str = "helix", duration: float = 10.0) -> TrajectoryPlan:
    """The first run's trajectory (module docstring)."""
    if shape not in TRAJECTORIES:
        raise DrakeCableError(f"--trajectory: expected one of {', '.join(TRAJECTORIES)}, got {shape!r}")
    q0 = robot.q_initial
    workspace = estimate_workspace(robot)
    space = robot.operational_space
    extent = workspace.extent
    x0 = robot.operational_point(q0)
    if not space.spec.points:  # orientation only: turn about world z
        amplitude = WORKSPACE_SHARE * math.pi
        section = {"shape": "hold", "duration": duration}
        section["orientation"] = {"axis": [0.0, 0.0, 1.0], "amplitude": amplitude, "cycles": 1.0}
        notes = [f"orientation only: {amplitude:.4g} rad (5 % of π) about world z, one cycle"]
        return TrajectoryPlan(section, amplitude, workspace, [], notes)
    own = [int(a) for a in space.point_rows[0]]
    movable = [a for a in movable_axes(robot, q0) if a in own]
    size = _round(WORKSPACE_SHARE * float(np.max(extent[own])))
    notes = [
        f"workspace (estimated: the operational point over q_initial and {workspace.samples} seeded "
        f"poses within the joint limits): x {extent[0]:.4g} m, y {extent[1]:.4g} m, z {extent[2]:.4g} m",
        f"size s = 5 % of the largest side over the axes {''.join(_AXES[a] for a in own)}: {size:.4g} m",
    ]
    lost = [a for a in own if a not in movable]
    if lost:
        notes.append(
            f"the point cannot move along {''.join(_AXES[a] for a in lost)} at q_initial (a singular "
            "start pose): the trajectory leaves that axis alone"
        )
    if not movable or not size > 0.0:
        notes.append("the point cannot move at all at q_initial: it holds its start")
        return TrajectoryPlan({"shape": "hold", "duration": duration}, 0.0, workspace, [], notes)
    to_centre = workspace.centre - x0
    by_extent = sorted(movable, key=lambda a: (-extent[a], a))
    if shape == "helix" and len(movable) >= 3:
        k = by_extent[-1]
        u, w = sorted(a for a in movable if a != k)
        if np.cross(np.eye(3)[u], np.eye(3)[w])[k] * (1.0 if to_centre[k] >= 0.0 else -1.0) < 0.0:
            u, w = w, u
        section = {
            "shape": "spherical_helix",
            "duration": duration,
            "radius": _round(size / 2.0),
            "height": size,
            "turns": 2,
            "plane": _plane(u, w),
        }
        notes.append(
            f"helix: 2 turns, radius s/2, height s along {'+' if to_centre[k] >= 0 else '-'}{_AXES[k]} "
            "(the movable axis of the smallest extent, towards the workspace's centre)"
        )
    else:
        pair = (
            by_extent[:2]
            if len(by_extent) >= 2
            else [by_extent[0], next(a for a in range(3) if a != by_extent[0])]
        )
        # the circle's centre is x0 − (s/2) u: take as u the axis along which the centre lies furthest
        # on the negative side, so that the circle runs towards the workspace's centre
        u, w = sorted(pair, key=lambda a: to_centre[a])
        section = {
            "shape": "circle",
            "duration": duration,
            "radius": _round(size / 2.0),
            "plane": _plane(u, w),
        }
        why = (
            "" if shape == "circle" else f" (a helix needs three movable axes, the point has {len(movable)})"
        )
        notes.append(f"circle: one turn of radius s/2 in the {_plane(u, w)} plane{why}")
    return TrajectoryPlan(section, size, workspace, [_AXES[a] for a in movable], notes)


def _robot_field(model: str) -> str:
    """What the scenario's ``robot`` says: a bundled name as it is, a file as an absolute path."""
    if str(model) in bundled_models() and not Path(model).exists():
        return str(model)
    return str(Path(model).resolve())


def write_first_scenario(model: str, out_dir: str | Path, shape: str = "helix", duration: float = 10.0):
    """Write ``out_dir/scenario.yaml`` for a first run on ``model`` (a bundled name or a model
    file); returns (path, robot, plan)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0.0):
        raise DrakeCableError(f"--duration: must be a positive number of seconds, got {duration}")
    robot = load_robot(model)
    plan = plan_trajectory(robot, shape, float(duration))
    limit = TRACKING_GOAL * plan.size if plan.size > 0.0 and robot.operational_space.spec.points else 0.5
    scenario = {
        "name": f"try_{robot.name}",
        "robot": _robot_field(model),
        "trajectory": plan.section,
        "controller": generic_controller(robot),
        "theta": {"alpha": 1.0e-6, "beta": 0.0},
        "simulation": {"max_tracking_error": _round(limit)},
    }
    header = [
        f"# A first run of {robot.name}, written by `drake-cable try` (edit freely, then",
        "#   drake-cable run THIS_FILE --out DIR",
        "# reproduces it). Untuned: bmarm_star's settings (100 Hz, kp 200, kd 28, alpha 1e-6,",
        "# beta 0, manipulability where the robot has cable-driven coordinates) plus the null-space",
        "# damping / posture term (controller.null_space) and the damped pseudo-inverse",
        "# (controller.pseudoinverse_damping); see docs/choices.md. The run fails when the",
        f"# tracking error exceeds {TRACKING_GOAL:.0%} of the trajectory's size (simulation.max_tracking_error).",
        "# The trajectory:",
        *[f"#   - {note}" for note in plan.notes],
        "",
    ]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "scenario.yaml"
    path.write_text("\n".join(header) + yaml.safe_dump(scenario, sort_keys=False, default_flow_style=None))
    return path, robot, plan


@dataclass
class FirstRun:
    """A first run: its result, the scenario file, the trajectory plan."""

    result: RunResult
    scenario_file: Path
    plan: TrajectoryPlan


def first_run(
    model: str,
    out_dir: str | Path,
    *,
    shape: str = "helix",
    duration: float = 10.0,
    animation: bool = True,
    progress: bool = False,
) -> FirstRun:
    """``drake-cable try``: write the scenario file, run it as ``run`` would from that file, and
    write the outputs (summary.json gets a ``first_run`` section: size, goal, workspace)."""
    path, _, plan = write_first_scenario(model, out_dir, shape, duration)
    scenario = load_scenario(path)
    built = build_closed_loop(scenario)
    try:
        result = simulate(built, progress=progress)
    finally:
        built.close()
    ws = plan.workspace
    result.summary["first_run"] = {
        "scenario_file": str(path),
        "trajectory_size": plan.size,
        "tracking_goal": TRACKING_GOAL * plan.size,
        "moving_axes": "".join(plan.axes),
        "workspace_lower": ws.lower.tolist(),
        "workspace_upper": ws.upper.tolist(),
    }
    write_run(result, out_dir, scenario, built.robot, animation=animation)
    return FirstRun(result, path, plan)
