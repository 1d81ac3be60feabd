"""The candidate trajectories of a first run (``drake-cable try``) and how one is chosen: quasi-
static dry runs with the start's posture kept, and, where none is held that way, a planned held
joint path (:mod:`drake_cable.control.held_path`). :func:`drake_cable.first_run.plan_trajectory` sizes the
trajectory and calls :func:`choose_path`; the rules are in :mod:`drake_cable.first_run`'s docstring.
"""

from __future__ import annotations

import numpy as np

from drake_cable.config.trajectory import TrajectoryConfig
from drake_cable.control.held_path import plan_held_path
from drake_cable.control.null_space import null_space_projector
from drake_cable.control.tracking import tracking_error, weighted_pseudoinverse
from drake_cable.model.robot import CableRobot
from drake_cable.model.statics import holding_actuation, passive_growth_rate
from drake_cable.trajectories import make_trajectory

__all__ = [
    "AXES",
    "DRY_RUN_DAMPING",
    "FAST_MODE",
    "TRACKING_GOAL",
    "candidates",
    "choose_path",
    "dry_run_path",
    "path_growth_rate",
    "round6",
    "static_dry_run",
]

#: The run fails when the tracking error exceeds this share of the trajectory's size.
TRACKING_GOAL = 0.10
#: The damping δ of the dry run's pseudo-inverse (the generic settings' pseudoinverse_damping).
DRY_RUN_DAMPING = 0.01
#: ωT_s above which a mode growing under the held actuation is "fast": the trajectory prefers
#: paths that keep every mode below it, and where the start pose has a fast mode the null-space
#: term corrects its gains for the modes (``null_space.held_modes``; it costs 2n evaluations of
#: M, B, G and a small QP per tick, so only there).
FAST_MODE = 1.0
#: The world axes by index.
AXES = "xyz"


def round6(x: float) -> float:
    """Six significant digits: what the scenario file says (and the run then uses)."""
    return float(f"{x:.6g}")


def _plane(u: int, w: int) -> str:
    return AXES[u] + AXES[w]


def _helix_section(size: float, duration: float, plane: dict) -> dict:
    """A spherical helix of 2 turns, radius s/2, height s; ``plane``: {"plane": …} or
    {"plane_vectors": …}."""
    return {"shape": "spherical_helix", "duration": duration, "radius": round6(size / 2.0), "height": size,
            "turns": 2, **plane}  # fmt: skip


def _helix(k: int, sign: float, movable, size: float, duration: float):
    """A helix rising along ``sign``·axis k, in the plane of the other two movable axes."""
    u, w = sorted(a for a in movable if a != k)
    if np.cross(np.eye(3)[u], np.eye(3)[w])[k] * sign < 0.0:
        u, w = w, u
    section = _helix_section(size, duration, {"plane": _plane(u, w)})
    return section, f"helix: 2 turns, radius s/2, height s along {'+' if sign > 0 else '-'}{AXES[k]}"


def _circle_section(size: float, duration: float, plane: dict) -> dict:
    """One turn of radius s/2 through x0, its centre at x0 − (s/2) u; ``plane`` as for
    :func:`_helix_section`."""
    return {"shape": "circle", "duration": duration, "radius": round6(size / 2.0), **plane}


def _circle(u: int, w: int, size: float, duration: float):
    """A circle through x0 with its centre at x0 − (s/2) u."""
    section = _circle_section(size, duration, {"plane": _plane(u, w)})
    return (
        section,
        f"circle: one turn of radius s/2 in the {_plane(u, w)} plane, centre at x0 - s/2 {AXES[u]}",
    )


def candidates(shape: str, movable, extent, to_centre, size: float, duration: float) -> tuple[list, list]:
    """The trajectories to consider as (axis-aligned, inward) lists of (section, description),
    preferred first. Axis-aligned: helices about the movable axes of the smallest extent first,
    rising towards the workspace's centre first; then circles in the planes of the largest
    extents, on the centre's side first. Inward (:func:`_toward_centre`): about the direction
    to the workspace's centre."""
    return _axis_aligned(shape, movable, extent, to_centre, size, duration), _toward_centre(
        shape, movable, to_centre, size, duration
    )


def _axis_aligned(shape: str, movable, extent, to_centre, size: float, duration: float) -> list:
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


def _toward_centre(shape: str, movable, to_centre, size: float, duration: float) -> list:
    """Candidates about n̂, the direction from x0 to the workspace's centre within the movable
    axes: a helix rising along n̂ (three movable axes), and circles whose centre is x0 + (s/2) n̂
    in the plane of n̂ and a world axis (the axes least aligned with n̂ first; one circle for two
    movable axes). Their planes are given as ``plane_vectors``."""
    if len(movable) < 2:
        return []
    c = np.zeros(3)
    c[movable] = np.asarray(to_centre)[movable]
    norm = float(np.linalg.norm(c))
    if norm == 0.0:
        return []
    n_hat = c / norm
    axes = sorted(movable, key=lambda a: (abs(n_hat[a]), a))
    direction = "[" + ", ".join(f"{v:.3g}" for v in n_hat) + "]"

    def perpendicular(a):
        e = np.eye(3)[a]
        w = e - (e @ n_hat) * n_hat
        return w / np.linalg.norm(w)

    def vector(v):
        return [round6(x) for x in v]

    out = []
    if shape == "helix" and len(movable) >= 3:
        u = perpendicular(axes[0])
        w = np.cross(n_hat, u)  # u × w = n̂: the helix rises towards the centre
        section = _helix_section(size, duration, {"plane_vectors": [vector(u), vector(w)]})
        out.append(
            (
                section,
                f"helix: 2 turns, radius s/2, height s rising towards the workspace's centre (direction {direction})",
            )
        )
    for a in axes[: 1 if len(movable) == 2 else 2]:
        if abs(n_hat[a]) > 0.95:
            continue
        section = _circle_section(
            size, duration, {"plane_vectors": [vector(-n_hat), vector(perpendicular(a))]}
        )
        out.append(
            (
                section,
                f"circle: one turn of radius s/2 in the plane of {AXES[a]} and the direction to the workspace's "
                f"centre {direction}, centre at x0 + s/2 towards it",
            )
        )
    return out


def choose_path(robot: CableRobot, axis_aligned: list, inward: list, size: float, rate_hz: float = 100.0):
    """The candidate to run, a note saying why, and a posture path (rows) or None: the first of
    the axis-aligned, then the inward candidates chosen by the quasi-static dry run with the
    start's posture kept (:func:`_statically_feasible`); if none is held that way and tensions
    hold the start, the first (inward ones first: they stay reachable) with a planned held path
    (:func:`_along_held_path`), whose rows the null-space posture then follows."""
    chosen, note, held = _statically_feasible(robot, axis_aligned + inward, size, rate_hz)
    if held or holding_actuation(robot, robot.q_initial) is None:
        return chosen, note, None
    found = _along_held_path(robot, inward + axis_aligned, size)
    if found is None:
        return chosen, note + "; no planned held joint path along any candidate either", None
    chosen, path = found
    note = (
        "chosen: no candidate is held with the start's posture kept; this one is held along a "
        f"planned joint path (static tension margin >= {float(path.margins.min()):.3g}, "
        "drake_cable.control.held_path) that the null-space posture follows (controller.null_space.posture_path)"
    )
    return chosen, note, path.rows()


def _along_held_path(robot: CableRobot, candidates: list, size: float):
    """The first candidate with a held path (:func:`~drake_cable.control.held_path.plan_held_path`,
    reached within a quarter of the tracking goal as in the dry run) and the path; None if none."""
    for section, description in candidates:
        path = plan_held_path(robot, _trajectory(robot, section), 0.25 * TRACKING_GOAL * size)
        if path.stop is None:
            return (section, description), path
    return None


def _trajectory(robot: CableRobot, section: dict):
    """The trajectory of a candidate's ``trajectory`` section, from q_initial."""
    config = TrajectoryConfig(**{k: v for k, v in section.items() if k != "orientation"})
    return make_trajectory(config, robot, robot.q_initial)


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
    q0 = robot.q_initial
    trajectory = _trajectory(robot, section)
    space = robot.operational_space
    orientation = space.tracking_orientation
    damping = DRY_RUN_DAMPING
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
        a = holding_actuation(robot, q)
        if np.linalg.norm(miss) > 0.25 * TRACKING_GOAL * size or a is None:
            return float(t), held
        held.append((q.copy(), a))
    return None, held


def path_growth_rate(robot: CableRobot, held) -> float:
    """The fastest held-actuation growth rate ω [1/s] over a dry run's held samples
    (:func:`~drake_cable.model.statics.passive_growth_rate` at each (q, a))."""
    return max((passive_growth_rate(robot, q, a) for q, a in held), default=0.0)


def _statically_feasible(robot: CableRobot, candidates: list, size: float, rate_hz: float = 100.0):
    """The candidate to run, a note saying why, and whether it is held: the first reached and
    held statically along its whole path whose held modes stay slow enough for a per-tick
    correction (ωT_s ≤ ``FAST_MODE``, :func:`path_growth_rate`); if every such path has a faster
    mode, the one whose fastest mode is slowest; if none is held, the first (held False)."""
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
        return (section, description), note, True
    if fast:
        omega, i = min(fast)
        note = (
            f"chosen: of the {len(fast)} candidates reached and held statically along their whole path, "
            f"each has a mode growing faster than ωT_s = {FAST_MODE:g} per tick at {rate_hz:g} Hz "
            f"under its held tensions somewhere on it; this one's fastest is the slowest (ω = {omega:.3g}/s)"
        )
        return candidates[i], note, True
    return (
        candidates[0],
        (
            f"no candidate is reached and held statically along its path (the preferred one leaves at t = {first:.2f} s): "
            "expect the run to fail"
        ),
        False,
    )
