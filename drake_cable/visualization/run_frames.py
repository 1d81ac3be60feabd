"""A run's trace as animation frames: subsampled ticks, the robot's geometry at each, tensions
against their bounds, the reference and travelled paths, and the moments to mark.

**Active avoidance** (marked on the timeline and the travelled path) is a tick where the
controller imposed at least one hard row (``hard_rows_active > 0``: a velocity-level limit near
an undesirable state) or where the interference term's weight w(q) exceeds
:data:`AVOIDANCE_WEIGHT` (the cable-link distance is well inside its buffer). The manipulability
and joint-limit terms act continuously through the cost (β > 0) and are not marked; their
values are shown as readouts. The **failure** is the summary's ``failure_time`` and reason; a
failed run's trace ends there, so the last frame shows the robot at the failure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_cable.visualization.palette import tension_fraction
from drake_cable.visualization.scene import RobotLayout, SceneGeometry, robot_geometry

#: Interference weight above which the avoidance counts as active (w ∈ [0, 1]; see module doc).
AVOIDANCE_WEIGHT = 0.5
#: Default playback frame rate ceiling [frames per simulated second].
MAX_FPS = 30.0


@dataclass
class RunFrames:
    """A run prepared for playback.

    Attributes:
        ticks: (F,) trace rows shown. t: (F,) their times [s].
        geometry: the scene at those ticks (F frames).
        tensions: (F, m) [N]; tension_fraction: (F, m) in [0, 1] of [f_min, f_max].
        reference_path, travelled_path: (F, 3) world positions of the reference and of the
            operational point [m] (position spaces with fewer than three axes: the uncontrolled
            axes of the reference are the travelled ones).
        avoidance_active: (F,) bool. avoidance_intervals: [(t0, t1), ...] [s], from every tick.
        duration: [s] of the trace. planned_duration: [s] the scenario's run (the summary's
            ``duration``; longer than the trace when the run failed).
        success, failure_time [s] or None, failure_reason.
        readouts: name → (label, unit, (F,) values) shown next to the time.
    """

    ticks: np.ndarray
    t: np.ndarray
    geometry: SceneGeometry
    tensions: np.ndarray
    tension_fraction: np.ndarray
    reference_path: np.ndarray
    travelled_path: np.ndarray
    avoidance_active: np.ndarray
    avoidance_intervals: list[tuple[float, float]]
    duration: float
    planned_duration: float
    success: bool
    failure_time: float | None
    failure_reason: str | None
    readouts: dict[str, tuple[str, str, np.ndarray]]


def frame_ticks(t: np.ndarray, max_fps: float = MAX_FPS) -> np.ndarray:
    """Indices of the ticks to show: every k-th tick so that frames are ≤ ``max_fps`` per
    simulated second, always with the first and the last tick."""
    K = len(t)
    if K == 0:
        return np.zeros(0, dtype=int)
    dt = float(np.median(np.diff(t))) if K > 1 else 1.0
    stride = max(1, math.ceil(1.0 / (max_fps * dt))) if dt > 0 else 1
    ticks = np.arange(0, K, stride)
    return ticks if ticks[-1] == K - 1 else np.append(ticks, K - 1)


def active_avoidance(diagnostics: np.ndarray, names) -> np.ndarray:
    """(K,) bool per tick: hard rows imposed or interference weight > AVOIDANCE_WEIGHT."""
    col = {str(name): i for i, name in enumerate(names)}
    active = np.zeros(len(diagnostics), dtype=bool)
    if "hard_rows_active" in col:
        active |= diagnostics[:, col["hard_rows_active"]] > 0
    if "interference_weight" in col:
        active |= np.nan_to_num(diagnostics[:, col["interference_weight"]]) > AVOIDANCE_WEIGHT
    return active


def intervals(t: np.ndarray, flags: np.ndarray) -> list[tuple[float, float]]:
    """Maximal runs of True in ``flags`` as (start, end) times; a run ends one tick after its
    last flagged tick (the tick's own duration) or at the last time."""
    if not len(t) or not flags.any():
        return []
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    padded = np.concatenate([[False], flags, [False]]).astype(int)
    starts = np.flatnonzero(np.diff(padded) == 1)
    ends = np.flatnonzero(np.diff(padded) == -1) - 1
    return [(float(t[s]), float(min(t[e] + dt, t[-1] + dt))) for s, e in zip(starts, ends)]


def reference_positions(layout: RobotLayout, x_d: np.ndarray, travelled: np.ndarray) -> np.ndarray:
    """(F, 3) world reference positions from x_d rows (F, r) (see RunFrames)."""
    ref = travelled.copy()
    if layout.operational_type == "pose":
        ref[:] = x_d[:, :3]
    else:
        axes = ["xyz".index(a) for a in layout.operational_axes]
        ref[:, axes] = x_d[:, : len(axes)]
    return ref


def run_frames(robot, layout: RobotLayout, trace: dict, summary: dict, max_fps: float = MAX_FPS) -> RunFrames:
    """Frames of a run (``RunResult.trace`` / ``trace.npz`` and its summary) for playback."""
    t = np.asarray(trace["t"], dtype=float)
    ticks = frame_ticks(t, max_fps)
    geometry = robot_geometry(robot, layout, np.asarray(trace["q"])[ticks])
    tensions = np.asarray(trace["a"], dtype=float)[:, : layout.m]
    fraction = tension_fraction(tensions, layout.tension_min, layout.tension_max)[ticks]
    names = [str(n) for n in trace["diagnostics_names"]]
    diag = np.asarray(trace["diagnostics"], dtype=float)
    active = active_avoidance(diag, names)
    travelled = geometry.op_point
    reference = reference_positions(layout, np.asarray(trace["x_d"])[ticks], travelled)
    e = np.asarray(trace["e"], dtype=float)
    e_pos = e[:, :3] if layout.operational_type == "pose" else e
    readouts = {"error": ("‖e‖", "mm", np.linalg.norm(e_pos, axis=1)[ticks] * 1e3)}
    col = {n: i for i, n in enumerate(names)}
    for name, label, unit, scale in (
        ("delta_min", "δ_min", "m", 1.0),
        ("manipulability", "K(q)", "", 1.0),
        ("interference_weight", "w", "", 1.0),
        ("hard_rows_active", "hard rows", "", 1.0),
    ):
        if name in col:
            values = diag[ticks, col[name]] * scale
            if np.any(np.isfinite(values)) and (name != "interference_weight" or np.any(values > 0)):
                readouts[name] = (label, unit, values)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    duration = float(t[-1] + dt) if len(t) else 0.0
    return RunFrames(
        ticks=ticks,
        t=t[ticks],
        geometry=geometry,
        tensions=tensions[ticks],
        tension_fraction=fraction,
        reference_path=reference,
        travelled_path=travelled.copy(),
        avoidance_active=active[ticks],
        avoidance_intervals=intervals(t, active),
        duration=duration,
        planned_duration=max(duration, float(summary.get("duration") or 0.0)),
        success=bool(summary.get("success", True)),
        failure_time=summary.get("failure_time"),
        failure_reason=summary.get("failure_reason"),
        readouts=readouts,
    )
