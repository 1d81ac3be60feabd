"""A first run on any model (``drake-cable try MODEL``): a small trajectory sized from the model's
workspace, generic untuned controller settings, the outputs of ``run`` and the editable scenario
file that reproduces it (``drake-cable run DIR/scenario.yaml``).

**The trajectory.** The workspace is the static (wrench-feasible) workspace, estimated
(:func:`~drake_cable.model.workspace.estimate_workspace`): the bounding box of the operational
point over the poses that tensions within their bounds hold at rest (B a = G, the pre-flight's
check), among the start pose, 200 seeded poses within the joint limits and 7 points on the
joint-space segment from the start to each. The trajectory's size s is 5 % of the box's largest
side over the point's operational axes. It moves only along the axes
the point can move along at the start pose (:func:`~drake_cable.model.workspace.movable_axes`: a
straight arm cannot move along itself). ``helix``: a spherical helix of 2 turns, radius s/2,
height s, about one movable axis, in the plane of the other two; ``circle``: one turn of radius
s/2 in the plane of two movable axes. Candidates (:mod:`drake_cable.first_paths`) are tried in
order: helices about the axes of the smallest workspace extent first, rising towards the box's
centre first; then circles in the planes of the largest extents, their centre on the box's side
first (a helix needs three movable axes); then, in planes given by vectors, the helix rising
along the direction to the box's centre and circles whose centre lies that way. The first whose
quasi-static dry run (:func:`~drake_cable.first_paths.static_dry_run`: the start's posture
kept) reaches and holds every sample with tensions within bounds, the fastest mode growing under
the held tensions along it staying at ωT_s ≤ ``FAST_MODE``
(:func:`~drake_cable.first_paths.path_growth_rate`), is taken; if every held path has a faster
mode, the one whose fastest is slowest. If none is held with the start's posture but tensions
hold the start, the self-motion is planned instead (:mod:`drake_cable.control.held_path`: at each
sample, the pose with the largest static tension margin within 0.1 rad of the previous): the
first candidate (the inward ones first) with a held joint path is taken, and the controller's
null-space posture follows that path (``null_space.posture_path``). If none, the first, with a
note. An orientation-only space turns by 5 % of π about world z; the orientation rows of a pose
are held.

**The controller** (:func:`generic_controller`): bmarm_star's settings (100 Hz, K_p = 200,
K_d = 28, α = 10⁻⁶, β = 0, manipulability on where the robot has cable-driven coordinates) plus
the null-space damping / posture term and the damped pseudo-inverse (docs/choices.md gives the
values and why); where the start pose, held by its static tensions, has a mode growing faster
than ωT_s = ``FAST_MODE`` per tick, the term's gains are corrected for those modes
(``null_space.held_modes``, :func:`~drake_cable.control.null_space.held_mode_gains`). The run fails when the tracking error exceeds 10 % of s, so ``success`` means
the robot followed the trajectory within that bound for the whole run (an orientation-only
space has no position error: its goal, 10 % of the amplitude, is reported, not enforced).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from drake_cable.closed_loop import build_closed_loop
from drake_cable.config.trajectory import MAX_DURATION
from drake_cable.errors import DrakeCableError
from drake_cable.first_paths import (
    AXES,
    DRY_RUN_DAMPING,
    FAST_MODE,
    TRACKING_GOAL,
    candidates,
    choose_path,
    round6,
)
from drake_cable.model.model_library import bundled_models
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.statics import minimum_norm_actuation, passive_growth_rate
from drake_cable.model.workspace import Workspace, estimate_workspace, movable_axes
from drake_cable.outputs import SCENARIO_FILE, prepare_run_folder, write_run
from drake_cable.run_loop import RunResult, simulate
from drake_cable.scenario import parse_scenario

__all__ = [
    "GENERIC_CONTROLLER",
    "TRAJECTORIES",
    "TRACKING_GOAL",
    "WORKSPACE_SHARE",
    "FirstRun",
    "TrajectoryPlan",
    "first_run",
    "first_scenario",
    "generic_controller",
    "plan_trajectory",
    "write_first_scenario",
]

#: The shapes ``try`` offers.
TRAJECTORIES = ("helix", "circle")
#: The trajectory's size as a share of the workspace's largest side.
WORKSPACE_SHARE = 0.05
#: The generic untuned settings of the controller section (bmarm_star's + the damping term).
GENERIC_CONTROLLER = {
    "rate_hz": 100,
    "kp": [200],
    "kd": [28],
    "manipulability": {"enabled": True, "k1": 1.0},
    "null_space": {"weight": 10.0, "stiffness": 0.2, "damping": 1.0},
    "pseudoinverse_damping": DRY_RUN_DAMPING,
}


@dataclass
class TrajectoryPlan:
    """The trajectory ``try`` chose: the scenario's ``trajectory`` section and why.

    Attributes:
        section: the ``trajectory`` mapping of the scenario file.
        size: s [m] (for an orientation-only space: the amplitude [rad]). workspace: the estimate.
        axes: the world axes the point moves along. notes: the choices, for the file's header.
        posture_path: rows [t, q] of a planned held path for the null-space posture
            (``controller.null_space.posture_path``), where the start's posture cannot be kept.
    """

    section: dict
    size: float
    workspace: Workspace
    axes: list[str]
    notes: list[str]
    posture_path: list[list[float]] | None = None


def generic_controller(robot: CableRobot, rate_hz: float = 100.0) -> dict:
    """The ``controller`` section of a first run (module docstring)."""
    section = copy.deepcopy(GENERIC_CONTROLLER)
    section["rate_hz"] = rate_hz
    if robot.m == 0 or len(robot.cable_driven_coordinates) == 0:
        section["manipulability"] = {"enabled": False}
    a0 = minimum_norm_actuation(robot, robot.q_initial)
    if a0 is not None and passive_growth_rate(robot, robot.q_initial, a0) / rate_hz > FAST_MODE:
        section["null_space"]["held_modes"] = True
    return section


def plan_trajectory(
    robot: CableRobot, shape: str = "helix", duration: float = 10.0, rate_hz: float = 100.0
) -> TrajectoryPlan:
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
    size = round6(WORKSPACE_SHARE * float(np.max(extent[own])))
    notes = [
        f"workspace (static, wrench-feasible: the box of the operational point over the poses that "
        f"tensions within bounds hold at rest, {workspace.held} of {workspace.tried} tried: q_initial, "
        f"{workspace.samples} seeded poses within the joint limits and points on the segments to them): "
        f"x {extent[0]:.4g} m, y {extent[1]:.4g} m, z {extent[2]:.4g} m",
        f"size s = 5 % of the largest side over the axes {''.join(AXES[a] for a in own)}: {size:.4g} m",
    ]
    lost = [a for a in own if a not in movable]
    if lost:
        notes.append(
            f"the point cannot move along {''.join(AXES[a] for a in lost)} at q_initial (a singular "
            "start pose): the trajectory leaves that axis alone"
        )
    if not movable or not size > 0.0:
        notes.append(
            "no pose tried other than the start is held by tensions within bounds: it holds its start"
            if workspace.held <= 1 and not size > 0.0
            else "the point cannot move at all at q_initial: it holds its start"
        )
        return TrajectoryPlan({"shape": "hold", "duration": duration}, 0.0, workspace, [], notes)
    to_centre = workspace.centre - x0
    axis_aligned, inward = candidates(shape, movable, extent, to_centre, size, duration)
    chosen, note, posture_path = choose_path(robot, axis_aligned, inward, size, rate_hz)
    section, description = chosen
    notes.append(description)
    notes.append(note)
    return TrajectoryPlan(section, size, workspace, [AXES[a] for a in movable], notes, posture_path)


def _robot_field(model: str) -> str:
    """What the scenario's ``robot`` says: a bundled name as it is, a file as an absolute path."""
    if str(model) in bundled_models() and not Path(model).exists():
        return str(model)
    return str(Path(model).resolve())


def fast_mode_note(robot: CableRobot, rate_hz: float) -> str | None:
    """A warning when the start pose, held by its static tensions, has a mode growing so fast
    (ωT_s > 1, :func:`~drake_cable.model.statics.passive_growth_rate`) that a per-tick
    correction at ``rate_hz`` cannot be expected to hold it; None otherwise."""
    a0 = minimum_norm_actuation(robot, robot.q_initial)
    if a0 is None:
        return None
    omega = passive_growth_rate(robot, robot.q_initial, a0)
    if omega / rate_hz <= 1.0:
        return None
    faster = int(math.ceil(omega / 0.5 / 100.0) * 100)
    return (
        f"held by its static tensions the start pose has a mode growing as e^(wt), w = {omega:.3g}/s: "
        f"wT = {omega / rate_hz:.2g} per tick at {rate_hz:g} Hz, more than a free-mass per-tick correction holds "
        f"(about 1): the run may diverge; the null-space term's gains are corrected for such modes "
        f"(controller.null_space.held_modes), and a rate of {faster} Hz gives wT = 0.5 (--rate {faster})"
    )


def first_scenario(model: str, shape: str = "helix", duration: float = 10.0, rate_hz: float = 100.0):
    """The text of the scenario file of a first run on ``model`` (a bundled name or a model
    file) at ``rate_hz``; returns (text, robot, plan)."""
    if not (isinstance(duration, (int, float)) and 0.0 < duration <= MAX_DURATION):
        raise DrakeCableError(
            f"--duration: must be a positive number of seconds up to {MAX_DURATION:g}, got {duration}"
        )
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and 0.0 < rate_hz <= 10_000.0):
        raise DrakeCableError(f"--rate: must be a control rate in (0, 10000] Hz, got {rate_hz}")
    robot = load_robot(model)
    plan = plan_trajectory(robot, shape, float(duration), float(rate_hz))
    warning = fast_mode_note(robot, rate_hz)
    if warning:
        plan.notes.append(warning)
    limit = TRACKING_GOAL * plan.size if plan.size > 0.0 and robot.operational_space.spec.points else 0.5
    controller = generic_controller(robot, rate_hz)
    if plan.posture_path is not None:
        controller["null_space"]["posture_path"] = plan.posture_path
    scenario = {
        "name": f"try_{robot.name}",
        "robot": _robot_field(model),
        "trajectory": plan.section,
        "controller": controller,
        "theta": {"alpha": 1.0e-6, "beta": 0.0},
        "simulation": {"max_tracking_error": round6(limit)},
    }
    header = [
        f"# A first run of {robot.name}, written by `drake-cable try` (edit freely, then",
        "#   drake-cable run THIS_FILE --out DIR",
        f"# reproduces it). Untuned: bmarm_star's settings ({rate_hz:g} Hz, kp 200, kd 28, alpha 1e-6,",
        "# beta 0, manipulability where the robot has cable-driven coordinates) plus the null-space",
        "# damping / posture term (controller.null_space) and the damped pseudo-inverse",
        "# (controller.pseudoinverse_damping); see docs/choices.md. The run fails when the",
        f"# tracking error exceeds {TRACKING_GOAL:.0%} of the trajectory's size (simulation.max_tracking_error).",
        "# The trajectory:",
        *[f"#   - {note}" for note in plan.notes],
        "",
    ]
    text = "\n".join(header) + yaml.safe_dump(scenario, sort_keys=False, default_flow_style=None)
    return text, robot, plan


def write_first_scenario(
    model: str, out_dir: str | Path, shape: str = "helix", duration: float = 10.0, rate_hz: float = 100.0
):
    """Write ``out_dir/scenario.yaml`` (:func:`first_scenario`); returns (path, robot, plan)."""
    text, robot, plan = first_scenario(model, shape, duration, rate_hz)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / SCENARIO_FILE
    path.write_text(text)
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
    rate_hz: float = 100.0,
    animation: bool = True,
    progress: bool = False,
) -> FirstRun:
    """``drake-cable try``: make the scenario file, run it as ``run`` would from that file, and
    write the outputs with the file as one set (summary.json gets a ``first_run`` section: size,
    goal, workspace). ``out_dir`` is checked before anything runs."""
    text, _, plan = first_scenario(model, shape, duration, rate_hz)
    out = prepare_run_folder(out_dir)  # before the run: a bad --out must not cost it
    path = out / SCENARIO_FILE
    scenario = parse_scenario(text, str(path))
    scenario.source = str(path)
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
        "notes": list(plan.notes),
        "workspace_lower": ws.lower.tolist(),
        "workspace_upper": ws.upper.tolist(),
    }
    write_run(result, out, scenario, built.robot, animation=animation, extra={SCENARIO_FILE: text})
    return FirstRun(result, path, plan)
