"""One run loop for both stations: advance tick by tick, detect failures, record the trace.

A run **fails** (it never crashes) before its first tick when its start pose has no feasible
actuation (``infeasible start pose``, :func:`~drake_cable.closed_loop.preflight`); and when the
controller reports an infeasible QP, a solver failure or a non-finite input; when the state becomes non-finite or the simulator raises; when
‖e‖ (position) exceeds ``simulation.max_tracking_error``; when the closest cable-link distance
drops below the interference hard limit (the paper "stopped the system once encountered"); or,
with an estimator, when forward kinematics does not converge. The failure time and reason are
recorded and the trace up to it is kept.

Where the station is hardware the loop also keeps real time and checks the link
(:class:`~drake_cable.realtime_session.HardwareSession`): the trace's q, v are then the
estimator's, a run also fails when the watchdog trips, the arm reports an emergency stop or motor
fault, the loop falls behind the wall clock, or a signal arrives (Ctrl-C, SIGTERM: "interrupted");
every such run ends with a hold command, and the summary gets ``loop_timing_ms`` and the link's
counters; the trace also holds the raw timing records ``loop_*`` [s] (one entry per command).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from drake_cable.closed_loop import CableRobotDiagram, reference_ticks
from drake_cable.control.diagnostics import DIAGNOSTIC_FIELDS, FIELD, OK
from drake_cable.errors import DrakeCableError
from drake_cable.kernels.qp import all_finite
from drake_cable.metrics import summarize, tracking_errors
from drake_cable.realtime_session import HardwareSession
from drake_cable.systems.estimator import EstimatorDiagnostics

__all__ = ["RunResult", "collect_trace", "simulate"]


@dataclass
class RunResult:
    """A run's ``summary`` (JSON-ready dict) and ``trace`` (dict of arrays, one row per tick)."""

    summary: dict
    trace: dict

    @property
    def success(self) -> bool:
        return bool(self.summary["success"])


def _progress_bar(total: int, label: str, enabled: bool):
    if not enabled:
        return None
    return tqdm(total=total, desc=label, unit="tick", leave=False, mininterval=0.5)


class _TickCheck:
    """The failure reason after one tick, or None: the scenario's limits looked up once per run
    (this runs every tick)."""

    __slots__ = ("describe", "limit", "hard_limit")

    def __init__(self, built: CableRobotDiagram):
        self.describe = built.controller.law.describe
        self.limit = built.scenario.simulation.max_tracking_error
        interference = built.scenario.controller.interference
        self.hard_limit = interference.hard_limit if interference.enabled else None

    def __call__(self, diagnostics: np.ndarray, q: np.ndarray, estimator) -> str | None:
        """``diagnostics``: the controller's vector; ``q``: the plant's (or estimated) state;
        ``estimator``: the estimator's diagnostics, or None."""
        if estimator is not None:
            est = EstimatorDiagnostics(estimator)
            if est.converged < 0.5:
                return f"state estimator did not converge (length residual {est.residual:.3g} m)"
        status = diagnostics[FIELD.status]  # by index
        if status != OK:
            return f"controller: {self.describe(status, diagnostics[FIELD.solver_flag])}"
        if not all_finite(q):
            return "non-finite plant state"
        error = diagnostics[FIELD.tracking_error]
        if error > self.limit:
            return f"tracking error {error:.3g} m exceeds max_tracking_error {self.limit:g} m"
        delta_min = diagnostics[FIELD.delta_min]
        if self.hard_limit is not None and delta_min < self.hard_limit:
            return f"cable-link distance {delta_min:.4g} m below the hard limit {self.hard_limit:g} m"
        return None


def tick_count(built: CableRobotDiagram) -> int:
    """Control ticks of a whole run."""
    return reference_ticks(built.scenario, built.period)


def _advance(simulator, t: float) -> str | None:
    """Advance to t; any simulator error (not Ctrl-C) becomes the run's failure reason."""
    try:
        simulator.AdvanceTo(t)
    except DrakeCableError as exc:  # a named failure (e.g. undefined cable geometry)
        return f"simulation error: {exc}"
    except Exception as exc:  # noqa: BLE001 - any simulator error ends the run as a failure
        lines = str(exc).splitlines() or [""]
        return f"simulation error: {type(exc).__name__}: {lines[0]}"
    return None


def _summary(built: CableRobotDiagram, theta_used, failure_reason, failure_time, trace, wall, extra) -> dict:
    """The summary every run has: outcome, settings, ``summarize`` metrics, ``extra``, wall time."""
    duration = built.scenario.run_duration()
    summary = {
        "scenario": built.scenario.name,
        "robot": built.robot.name,
        **({"mode": "hardware"} if built.hardware is not None else {}),
        "success": failure_reason is None,
        "failure_time": failure_time,
        "failure_reason": failure_reason,
        "duration": duration,
        "control_rate_hz": 1.0 / built.period,
        "theta": [float(x) if math.isfinite(x) else str(x) for x in theta_used],  # "-inf": beta = 0
    }
    summary.update(summarize(built.robot, trace))
    if built.controller.law.notes:  # terms the robot has no use for (e.g. manipulability, no cables)
        summary["controller_notes"] = list(built.controller.law.notes)
    summary.update(extra)
    summary["wall_time_s"] = wall
    simulated = failure_time if failure_time is not None else duration
    summary["real_time_factor"] = simulated / wall if wall > 0 else None
    return summary


def simulate(
    built: CableRobotDiagram, theta: np.ndarray | None = None, *, progress: bool = False, on_start=None
) -> RunResult:
    """Run ``built``'s scenario once from its initial state (θ from the scenario unless given).
    Hardware: ``on_start`` is called (no arguments) once the arm answered and the loop runs."""
    n_ticks = tick_count(built)
    if n_ticks > built.reference_ticks:
        raise ValueError(
            f"{built.scenario.name}: the run is {n_ticks} ticks long but the diagram's reference was "
            f"sampled for {built.reference_ticks} (the duration grew after build_closed_loop): build it again"
        )
    period = built.period
    built.reset(theta)
    simulator = built.simulator
    context = simulator.get_mutable_context()
    ctrl_context = built.controller.GetMyContextFromRoot(context)
    theta_used = built.controller.get_theta(ctrl_context)
    est_context = built.estimator.GetMyContextFromRoot(context) if built.estimator is not None else None
    session = HardwareSession(built, on_start) if built.hardware is not None else None
    if session is None:
        plant_context = built.plant.GetMyContextFromRoot(context)

        def state():
            return built.plant.GetPositions(plant_context)
    else:
        state = session.state
    failure_reason, failure_time = None, None
    if built.preflight_failure is not None:  # the start pose cannot be held: no tick is run
        failure_reason, failure_time = built.preflight_failure, 0.0
    bar = None
    check = _TickCheck(built)
    # The controller's diagnostics as a view of its discrete state: the simulator copies each
    # update into the same storage, so the view reads every tick's values without a call.
    diag = ctrl_context.get_discrete_state(1).get_value()
    wall0 = time.perf_counter()
    try:
        if session is not None:
            failure_reason = session.start()
            wall0 = session.wall0
            failure_time = 0.0 if failure_reason is not None else None
        if failure_reason is None:
            bar = _progress_bar(n_ticks, built.scenario.name, progress)
            for k in range(1, n_ticks + 1):
                failure_reason = _advance(simulator, k * period)  # Ctrl-C propagates
                if failure_reason is not None:
                    failure_time = context.get_time()
                    break
                est = built.estimator.GetOutputPort("diagnostics").Eval(est_context) if est_context else None
                reason = (session.check(k * period) if session is not None else None) or check(
                    diag, state(), est
                )
                if reason is not None:
                    failure_reason, failure_time = reason, (k - 1) * period
                    break
                if bar is not None:
                    bar.update(1)
    except KeyboardInterrupt as exc:
        if session is None:
            raise
        failure_reason, failure_time = session.interrupted(exc)
    finally:
        if session is not None:
            session.finish()
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    trace = collect_trace(built, n_ticks, failure_time)
    extra = {}
    if session is not None:
        trace.update(session.trace_extras())
        extra = session.summary_extras(trace, wall)
    return RunResult(_summary(built, theta_used, failure_reason, failure_time, trace, wall, extra), trace)


def collect_trace(built: CableRobotDiagram, n_ticks: int, failure_time: float | None) -> dict:
    """The per-tick trace from the loggers: row k holds tick k (time t_k): the state and
    reference at t_k and the actuation and diagnostics the controller computed from them.

    Loggers publish at the end of each simulator step, i.e. before the discrete update at the
    same time; so the controller outputs logged at t_{k+1} are those of tick k.
    """
    context = built.simulator.get_context()
    robot = built.robot
    logs = {name: logger.FindLog(context) for name, logger in built.loggers.items()}
    t = logs["state"].sample_times()
    keep = min(len(t) - 1, n_ticks)
    if failure_time is not None:
        keep = min(keep, int(np.searchsorted(t, failure_time + 1e-9)))
    keep = max(keep, 0)

    def rows(name):
        data = logs[name].data().T
        if name in ("actuation", "diagnostics", "commanded_lengths"):
            return data[1 : keep + 1].copy()
        return data[:keep].copy()

    state = rows("state")
    if built.plant is None:  # hardware mode: the estimator's state, model order
        q, v = state[:, : robot.n].copy(), state[:, robot.n :].copy()
    else:
        nq = built.plant.num_positions()
        q = robot.info.from_drake_q(state[:, :nq])
        v = robot.info.from_drake_v(state[:, nq:])
    r = robot.r
    reference = rows("reference")
    x_d = reference[:, :r]
    x, rotations = robot.operational_frames(q)
    e = tracking_errors(robot, x, x_d, rotations).reshape(keep, r)
    extra = {}
    for name in (
        "estimator",
        "hardware_status",
        "measured_lengths",
        "measured_tensions",
        "commanded_lengths",
    ):
        if name in logs:
            extra[name] = rows(name)
    return extra | {
        "t": t[:keep].copy(),
        "x_d": x_d,
        "xd_d": reference[:, r : 2 * r],
        "x": x,
        "e": e,
        "q": q,
        "v": v,
        "estimate": rows("estimate"),
        "a": rows("actuation"),
        "diagnostics": rows("diagnostics"),
        "diagnostics_names": np.array(DIAGNOSTIC_FIELDS),
    }
