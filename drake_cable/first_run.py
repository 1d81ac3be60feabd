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
s/2 in the plane of two movable axes. Candidates are tried in order (helices about the axes of
the smallest workspace extent first, rising towards the box's centre first; then circles in the
planes of the largest extents, their centre on the box's side first; a helix needs three
movable axes): the first whose quasi-static dry run (:func:`static_dry_run`) reaches and holds
every sample with tensions within bounds, the fastest mode growing under the held tensions
along it staying at ωT_s ≤ ``FAST_MODE`` (:func:`path_growth_rate`), is taken; if every held
path has a faster mode, the one whose fastest is slowest; if none is held, the first, with a note. An
orientation-only space turns by 5 % of π about world z; the orientation rows of a pose are held.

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
from drake_cable.config.trajectory import MAX_DURATION, TrajectoryConfig
from drake_cable.control.null_space import null_space_projector
from drake_cable.control.tracking import tracking_error, weighted_pseudoinverse
from drake_cable.errors import DrakeCableError
from drake_cable.model.model_library import bundled_models
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.statics import minimum_norm_actuation, passive_growth_rate
from drake_cable.model.workspace import Workspace, estimate_workspace, movable_axes
from drake_cable.outputs import SCENARIO_FILE, prepare_run_folder, write_run
from drake_cable.run_loop import RunResult, simulate
from drake_cable.scenario import parse_scenario
from drake_cable.trajectories import make_trajectory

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
#: The run fails when the tracking error exceeds this share of the trajectory's size.
TRACKING_GOAL = 0.10
#: The generic untuned settings of the controller section (bmarm_star's + the damping term).
GENERIC_CONTROLLER = {
    "rate_hz": 100,
    "kp": [200],
    "kd": [28],
    "manipulability": {"enabled": True, "k1": 1.0},
    "null_space": {"weight": 10.0, "stiffness": 0.2, "damping": 1.0},
    "pseudoinverse_damping": 0.01,
}
_AXES = "xyz"
#: ωT_s above which a mode growing under the held actuation is "fast": the trajectory prefers
#: paths that keep every mode below it, and where the start pose has a fast mode the null-space
#: term corrects its gains for the modes (``null_space.held_modes``; it costs 2n evaluations of
#: M, B, G and a small QP per tick, so only there).
FAST_MODE = 1.0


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


def _round(x: float) -> float:
    """Six significant digits: what the scenario file says (and the run then uses)."""
    return float(f"{x:.6g}")


def _plane(u: int, w: int) -> str:
    return _AXES[u] + _AXES[w]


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
    size = _round(WORKSPACE_SHARE * float(np.max(extent[own])))
    notes = [
        f"workspace (static, wrench-feasible: the box of the operational point over the poses that "
        f"tensions within bounds hold at rest, {workspace.held} of {workspace.tried} tried: q_initial, "
        f"{workspace.samples} seeded poses within the joint limits and points on the segments to them): "
        f"x {extent[0]:.4g} m, y {extent[1]:.4g} m, z {extent[2]:.4g} m",
        f"size s = 5 % of the largest side over the axes {''.join(_AXES[a] for a in own)}: {size:.4g} m",
    ]
    lost = [a for a in own if a not in movable]
    if lost:
        notes.append(
            f"the point cannot move along {''.join(_AXES[a] for a in lost)} at q_initial (a singular "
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
    candidates = _candidates(shape, movable, extent, to_centre, size, duration)
    chosen, note = _statically_feasible(robot, candidates, size, rate_hz)
    section, description = chosen
    notes.append(description)
    notes.append(note)
    return TrajectoryPlan(section, size, workspace, [_AXES[a] for a in movable], notes)


def _helix(k: int, sign: float, movable, size: float, duration: float):
    """A helix rising along ``sign``·axis k, in the plane of the other two movable axes."""
    u, w = sorted(a for a in movable if a != k)
    if np.cross(np.eye(3)[u], np.eye(3)[w])[k] * sign < 0.0:
        u, w = w, u
    section = {
        "shape": "spherical_helix",
        "duration": duration,
        "radius": _round(size / 2.0),
        "height": size,
        "turns": 2,
        "plane": _plane(u, w),
    }
    return section, f"helix: 2 turns, radius s/2, height s along {'+' if sign > 0 else '-'}{_AXES[k]}"


def _circle(u: int, w: int, size: float, duration: float):
    """A circle through x0 with its centre at x0 − (s/2) u."""
    section = {"shape": "circle", "duration": duration, "radius": _round(size / 2.0), "plane": _plane(u, w)}
    return (
        section,
        f"circle: one turn of radius s/2 in the {_plane(u, w)} plane, centre at x0 - s/2 {_AXES[u]}",
    )


def _candidates(shape: str, movable, extent, to_centre, size: float, duration: float) -> list:
    """The trajectories to consider, preferred first: helices about the movable axes of the
    smallest extent first, rising towards the workspace's centre first; then circles in the
    planes of the largest extents, on the centre's side first."""
    out = []
    if shape == "helix" and len(movable) >= 3:
        for k in sorted(movable, key=lambda a: (extent[a], a)):
            toward = 1.0 if to_centre[k] >= 0.0 else -1.0
            out += [_helix(k, toward, movable, size, duration), _helix(k, -toward, movable, size, duration)]
    others = [a for a in range(3) if a not in movable]
    pairs = [(a, b) for i, a in enumerate(movable) for b in movable[i + 1 :]]
    if not pairs:  # one movable axis: the circle's other axis is one the point does not track
        pairs = [(movable[0], others[0])]
    pairs.sort(key=lambda p: (-(extent[p[0]] + extent[p[1]]), p))
    for a, b in pairs:
        for u, w in sorted(((a, b), (b, a)), key=lambda uw: to_centre[uw[0]]):  # centre on the −u side first
            out.append(_circle(u, w, size, duration))
    return out


def static_dry_run(robot: CableRobot, section: dict, size: float, samples: int = 40) -> float | None:
    """The first time at which following ``section``'s trajectory quasi-statically from
    q_initial (differential inverse kinematics with the generic settings' damped pseudo-inverse,
    the self-motion held at q_initial) misses the path by more than a quarter of the tracking
    goal (out of reach) or reaches a pose that no tensions within their bounds hold at rest;
    None when every sample is reached and can be held."""
    return dry_run_path(robot, section, size, samples)[0]


def dry_run_path(robot: CableRobot, section: dict, size: float, samples: int = 40):
    """:func:`static_dry_run`'s stop time and the held samples along the way: a list of
    (q, a), a the minimum-norm static actuation at q."""
    config = TrajectoryConfig(**{k: v for k, v in section.items() if k != "orientation"})
    q0 = robot.q_initial
    trajectory = make_trajectory(config, robot, q0)
    space = robot.operational_space
    orientation = True if space.is_pose else (space.orientation_rows, space.orientation_axes)
    if not space.has_orientation:
        orientation = False
    damping = GENERIC_CONTROLLER["pseudoinverse_damping"]
    w_inv = np.ones(robot.n)
    q = q0.copy()
    held = []
    for t in np.linspace(0.0, trajectory.duration, samples + 1)[1:]:
        x_d = trajectory.evaluate(t)[0]
        for _ in range(4):  # Newton steps onto x_d, the self-motion pulled back to q_initial
            x, R = robot.operational_frame(q)
            J = robot.operational_jacobian(q)
            e = tracking_error(x, R, x_d, orientation)
            step = weighted_pseudoinverse(J, w_inv, damping) @ e
            q = q + step + null_space_projector(J, w_inv, damping) @ (q0 - q)
        x, R = robot.operational_frame(q)
        miss = tracking_error(x, R, x_d, orientation)[space.position_rows]
        a = minimum_norm_actuation(robot, q)
        if np.linalg.norm(miss) > 0.25 * TRACKING_GOAL * size or a is None:
            return float(t), held
        held.append((q.copy(), a))
    return None, held


def path_growth_rate(robot: CableRobot, held) -> float:
    """The fastest held-actuation growth rate ω [1/s] over a dry run's held samples
    (:func:`~drake_cable.model.statics.passive_growth_rate` at each (q, a))."""
    return max((passive_growth_rate(robot, q, a) for q, a in held), default=0.0)


def _statically_feasible(robot: CableRobot, candidates: list, size: float, rate_hz: float = 100.0):
    """The candidate to run, and a note saying why: the first reached and held statically along
    its whole path whose held modes stay slow enough for a per-tick correction (ωT_s ≤
    ``FAST_MODE``, :func:`path_growth_rate`); if every such path has a faster mode, the one
    whose fastest mode is slowest; if none is held, the first."""
    first = None
    fast = []
    for i, (section, description) in enumerate(candidates):
        stop, held = dry_run_path(robot, section, size)
        if stop is not None:
            first = stop if first is None else first
            continue
        omega = path_growth_rate(robot, held)
        if omega / rate_hz > FAST_MODE:
            fast.append((omega, i))
            continue
        skipped = i - len(fast)
        tried = f" (the {skipped} before it leave the reachable or static workspace)" if skipped else ""
        note = f"chosen: the first candidate reached and held statically along its whole path{tried}"
        if fast:
            note += (
                f"; {len(fast)} before it are held too but a mode grows faster than "
                f"ωT_s = {FAST_MODE:g} per tick at {rate_hz:g} Hz on their paths"
            )
        if section["shape"] != candidates[0][0]["shape"]:
            note += "; no helix is, so a circle instead"
        return (section, description), note
    if fast:
        omega, i = min(fast)
        note = (
            f"chosen: of the {len(fast)} candidates reached and held statically along their whole path, "
            f"each has a mode growing faster than ωT_s = {FAST_MODE:g} per tick at {rate_hz:g} Hz "
            f"under its held tensions somewhere on it; this one's fastest is the slowest (ω = {omega:.3g}/s)"
        )
        return candidates[i], note
    return candidates[0], (
        f"no candidate is reached and held statically along its path (the preferred one leaves at t = {first:.2f} s): "
        "expect the run to fail"
    )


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
    scenario = {
        "name": f"try_{robot.name}",
        "robot": _robot_field(model),
        "trajectory": plan.section,
        "controller": generic_controller(robot, rate_hz),
        "theta": {"alpha": 1.0e-6, "beta": 0.0},
        "simulation": {"max_tracking_error": _round(limit)},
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
