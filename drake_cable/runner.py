"""Run a scenario headless: simulate, detect failures, record the trace, write the outputs.

A run **fails** (it never crashes) when the controller reports an infeasible QP, a solver
failure or a non-finite input; when the plant state becomes non-finite or the simulator
raises; when ‖e‖ (position) exceeds ``simulation.max_tracking_error``; or when the closest
cable-link distance drops below the interference hard limit (the paper "stopped the system
once encountered"). The failure time and reason are recorded and the trace up to it is kept.

Outputs of :func:`run_scenario` with ``out_dir``: ``summary.json``, ``trace.npz`` (t, x_d, x,
e, q, v, a, diagnostics and their names) and PNG plots.

Hardware mode (a diagram with a ``hardware`` interface, no plant) runs in real time against the
arm: see :func:`_simulate_hardware`. The trace's q, v are then the estimator's, a run also fails
when the watchdog trips or the arm reports an emergency stop or motor fault, Ctrl-C ends it as the
failure "interrupted", every run ends with a hold command, and the summary gets ``loop_timing_ms``
and the link's counters; the trace also holds the raw wall-clock records ``loop_send_times``,
``loop_command_compute`` and ``loop_latencies`` [s] (one entry per command, not per tick).
"""

from __future__ import annotations

import gc
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_cable.control.reactive import DIAG, DIAGNOSTICS, OK
from drake_cable.diagram import CableRobotDiagram, build_diagram
from drake_cable.metrics import summarize, tracking_errors
from drake_cable.scenario import Scenario, scenario_to_dict
from drake_cable.serialization import write_json
from drake_cable.visualization.media import ANIMATION_ERROR_FILE, write_run_animation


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
    from tqdm import tqdm

    return tqdm(total=total, desc=label, unit="tick", leave=False, mininterval=0.5)


def _check_tick(built: CableRobotDiagram, diag: np.ndarray, q: np.ndarray, estimator_diag) -> str | None:
    """The failure reason after one tick, or None."""
    if estimator_diag is not None and estimator_diag[2] < 0.5:
        return f"state estimator did not converge (length residual {estimator_diag[0]:.3g} m)"
    status = diag[DIAG["status"]]
    if status != OK:
        return f"controller: {built.controller.law.describe(status, diag[DIAG['solver_flag']])}"
    if not np.all(np.isfinite(q)):
        return "non-finite plant state"
    limit = built.scenario.simulation.max_tracking_error
    err = diag[DIAG["tracking_error"]]
    if err > limit:
        return f"tracking error {err:.3g} m exceeds max_tracking_error {limit:g} m"
    interference = built.scenario.controller.interference
    delta = diag[DIAG["delta_min"]]
    if interference.enabled and delta < interference.hard_limit:
        return f"cable-link distance {delta:.4g} m below the hard limit {interference.hard_limit:g} m"
    return None


def _tick_count(built: CableRobotDiagram) -> int:
    return max(1, int(round(built.scenario.run_duration() / built.period)))


def _advance(simulator, t: float) -> str | None:
    """Advance to t; any simulator error (not Ctrl-C) becomes the run's failure reason."""
    try:
        simulator.AdvanceTo(t)
    except Exception as exc:  # noqa: BLE001 - any simulator error ends the run as a failure
        return f"simulation error: {type(exc).__name__}: {str(exc).splitlines()[0]}"
    return None


def _summary(
    built: CableRobotDiagram, theta_used, failure_reason, failure_time, trace, wall, **extra
) -> dict:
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
    summary.update(extra)
    summary["wall_time_s"] = wall
    simulated = failure_time if failure_time is not None else duration
    summary["real_time_factor"] = simulated / wall if wall > 0 else None
    return summary


def simulate(
    built: CableRobotDiagram, theta: np.ndarray | None = None, *, progress: bool = False
) -> RunResult:
    """Run ``built``'s scenario once from its initial state (θ from the scenario unless given)."""
    if built.hardware is not None:
        return _simulate_hardware(built, theta, progress=progress)
    scenario = built.scenario
    period = built.period
    n_ticks = _tick_count(built)
    built.reset(theta)
    simulator = built.simulator
    context = simulator.get_mutable_context()
    ctrl_context = built.controller.GetMyContextFromRoot(context)
    plant_context = built.plant.GetMyContextFromRoot(context)
    theta_used = built.controller.get_theta(ctrl_context)
    est_context = built.estimator.GetMyContextFromRoot(context) if built.estimator is not None else None
    failure_reason, failure_time = None, None
    bar = _progress_bar(n_ticks, scenario.name, progress)
    wall0 = time.perf_counter()
    for k in range(1, n_ticks + 1):
        failure_reason = _advance(simulator, k * period)
        if failure_reason is not None:
            failure_time = context.get_time()
            break
        diag = ctrl_context.get_discrete_state(1).get_value()
        est = (
            built.estimator.GetOutputPort("diagnostics").Eval(est_context)
            if est_context is not None
            else None
        )
        reason = _check_tick(built, diag, built.plant.GetPositions(plant_context), est)
        if reason is not None:
            failure_reason, failure_time = reason, (k - 1) * period
            break
        if bar is not None:
            bar.update(1)
    wall = time.perf_counter() - wall0
    if bar is not None:
        bar.close()
    trace = collect_trace(built, n_ticks, failure_time)
    return RunResult(_summary(built, theta_used, failure_reason, failure_time, trace, wall), trace)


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
        q = np.array([robot.info.from_drake_q(s[:nq]) for s in state]).reshape(keep, robot.n)
        v = np.array([robot.info.from_drake_v(s[nq:]) for s in state]).reshape(keep, robot.n)
    r = robot.r
    reference = rows("reference")
    x_d = reference[:, :r]
    frames = [robot.operational_frame(qk) for qk in q]
    x = np.array([f[0] for f in frames]).reshape(keep, r)
    rotations = np.array([f[1] for f in frames]) if robot.r == 6 and keep else None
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
        "diagnostics_names": np.array(DIAGNOSTICS),
    }


def write_run(
    result: RunResult,
    out_dir: str | Path,
    scenario: Scenario | None = None,
    robot=None,
    *,
    animation: bool = True,
) -> Path:
    """Write summary.json, trace.npz, the plots and (``animation``) animation.html into
    ``out_dir`` (created if needed)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = dict(result.summary)
    if scenario is not None:
        summary["settings"] = scenario_to_dict(scenario)
    write_json(out / "summary.json", summary)
    np.savez_compressed(out / "trace.npz", **result.trace)
    if robot is not None and len(result.trace["t"]):
        from drake_cable.plotting import plot_run

        try:
            plot_run(result, robot, scenario, out)
        except Exception as exc:  # noqa: BLE001 - a plot must never lose the results
            (out / "plot_error.txt").write_text(f"{type(exc).__name__}: {exc}\n")
        if animation:
            try:
                write_run_animation(result, robot, out)
            except Exception as exc:  # noqa: BLE001 - an animation must never lose the results
                (out / ANIMATION_ERROR_FILE).write_text(f"{type(exc).__name__}: {exc}\n")
    return out


def run_scenario(
    scenario: Scenario | str | Path,
    out_dir: str | Path | None = None,
    *,
    progress: bool = False,
    transport=None,
    lcm=None,
    animation: bool = True,
) -> RunResult:
    """Build, simulate and (with ``out_dir``) write one scenario run (``animation``: also
    animation.html).

    Hardware mode: ``transport`` / ``lcm`` as for ``build_diagram``; the link the diagram opened
    itself is closed at the end.
    """
    if not isinstance(scenario, Scenario):
        from drake_cable.scenario import load_scenario

        scenario = load_scenario(scenario)
    if scenario.mode == "hardware":
        built = build_diagram(scenario, transport=transport, lcm=lcm)
        try:
            result = simulate(built, progress=progress)
        finally:
            built.close()
    else:
        built = build_diagram(scenario)
        result = simulate(built, progress=progress)
    if out_dir is not None:
        write_run(result, out_dir, scenario, built.robot, animation=animation)
    return result


# ------------------------------------------------------------------------------ hardware mode

#: Python's thread switch interval during a hardware run [s]: the link reader and an in-process
#: emulator get the interpreter within this time (the default 5 ms is a whole control period).
HARDWARE_SWITCH_INTERVAL = 5e-4


def _hardware_reason(built: CableRobotDiagram, status: np.ndarray) -> str | None:
    """The failure reason from the hardware interface's status vector, or None."""
    from drake_cable.hardware.messages import FAULT_EMERGENCY_STOP, FAULT_MOTOR
    from drake_cable.systems.hardware import HW_STATUS

    hw = built.hardware
    cfg = hw.config
    if status[HW_STATUS["watchdog"]] >= 0.5:
        reason = (
            f"watchdog: no valid arm status for {cfg.watchdog_periods} control periods "
            f"({cfg.watchdog_periods * built.period * 1e3:.0f} ms); hold commands sent"
        )
        return reason + (f" ({hw.link_error})" if hw.link_error else "")
    fault = int(status[HW_STATUS["arm_fault"]])
    if fault & FAULT_EMERGENCY_STOP:
        return "arm fault: emergency stop"
    if fault & FAULT_MOTOR:
        return "arm fault: motor fault"
    return None


def _percentiles(values, *qs) -> list:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return [None if values.size == 0 else float(np.percentile(values, q)) for q in qs]


def loop_timing(built: CableRobotDiagram, trace: dict) -> dict:
    """``loop_timing_ms`` of a hardware run [ms]: the controller's tick time (``tick_*``), the
    command computation (forward dynamics, limits, message; ``command_*``), their sum per tick
    (``step_*``), the deviation of the wall-clock interval between consecutive sends from the period
    (``period_jitter_*``) and the latency send → first status acknowledging that command
    (``latency_*``)."""
    from drake_cable.control.reactive import DIAG

    timing = built.hardware.timing
    tick = trace["diagnostics"][:, DIAG["tick_time"]] * 1e3 if len(trace["t"]) else np.zeros(0)
    command = np.asarray(timing.command_compute) * 1e3
    k = min(len(tick), len(command))
    step = tick[:k] + command[:k]
    jitter = timing.period_jitter(built.period) * 1e3
    latency = np.asarray(timing.latencies) * 1e3
    out = {}
    for name, values in (
        ("tick", tick),
        ("command", command),
        ("step", step),
        ("period_jitter", jitter),
        ("latency", latency),
    ):
        p50, p99, p100 = _percentiles(values, 50, 99, 100)
        out.update({f"{name}_p50": p50, f"{name}_p99": p99, f"{name}_max": p100})
    out["step_mean"] = _percentiles(step, 50)[0] if step.size == 0 else float(np.mean(step))
    out["commands_sent"] = len(timing.send_times)
    out["commands_acknowledged"] = len(timing.latencies)
    return out


def _simulate_hardware(built: CableRobotDiagram, theta=None, *, progress: bool = False) -> RunResult:
    """One real-time run against the arm (hardware mode).

    Waits for the arm's first status (``hardware.connect_timeout``), re-anchors the simulator's
    real-time pacing, then advances tick by tick (with Python's thread switch interval lowered, the
    cyclic garbage collector off and, with ``hardware.pin_threads``, the threads on one CPU); after each tick it checks the controller, the
    estimator, the tracking error bound and the hardware status (watchdog, arm faults). Ctrl-C ends
    the run as the failure "interrupted". Whatever ends the run, a hold command is sent and the
    reader thread stopped; the outputs are complete up to the end.
    """
    from drake_cable.systems.hardware import HW_STATUS, LoopCpu

    scenario = built.scenario
    robot = built.robot
    hw = built.hardware
    period = built.period
    n_ticks = _tick_count(built)
    built.reset(theta)
    simulator = built.simulator
    context = simulator.get_mutable_context()
    ctrl_context = built.controller.GetMyContextFromRoot(context)
    hw_context = hw.GetMyMutableContextFromRoot(context)
    est_context = built.estimator.GetMyContextFromRoot(context)
    theta_used = built.controller.get_theta(ctrl_context)
    failure_reason, failure_time = None, None
    switch_interval = sys.getswitchinterval()
    sys.setswitchinterval(HARDWARE_SWITCH_INTERVAL)
    gc_enabled = gc.isenabled()  # a full collection can take longer than the watchdog allows
    gc.collect()
    gc.disable()
    previous_cpus = LoopCpu.pin() if hw.config.pin_threads else None  # the reader thread inherits it
    bar = None
    wall0 = time.perf_counter()
    try:
        try:
            connected = hw.connect(hw_context)
            for logger in built.loggers.values():
                logger.FindMutableLog(context).Clear()
            simulator.Initialize()  # logs t_0 with the first status; real-time pacing starts now
            wall0 = time.perf_counter()
            if not connected:
                where = hw.config.lcm_url if hw.config.transport == "lcm" else hw.config.serial_port
                hint = (
                    " (memq:// reaches only an arm in the same process: drake-cable run --emulate)"
                    if hw.config.transport == "lcm" and where.startswith("memq")
                    else ""
                )
                failure_reason = (
                    f"watchdog: no status from the arm within connect_timeout {hw.config.connect_timeout:g} s "
                    f"over {hw.config.transport} {where}{hint}"
                    + (f" ({hw.link_error})" if hw.link_error else "")
                )
                failure_time = 0.0
            else:
                bar = _progress_bar(n_ticks, scenario.name, progress)
                for k in range(1, n_ticks + 1):
                    failure_reason = _advance(simulator, k * period)  # Ctrl-C propagates
                    if failure_reason is not None:
                        failure_time = context.get_time()
                        break
                    diag = ctrl_context.get_discrete_state(1).get_value()
                    est = built.estimator.GetOutputPort("diagnostics").Eval(est_context)
                    x_hat = built.estimator.GetOutputPort("state_estimate").Eval(est_context)
                    reason = _hardware_reason(built, hw.status(hw_context)) or _check_tick(
                        built, diag, x_hat[: robot.n], est
                    )
                    if reason is not None:
                        failure_reason, failure_time = reason, (k - 1) * period
                        break
                    if bar is not None:
                        bar.update(1)
        except KeyboardInterrupt:
            failure_reason = "interrupted"
            failure_time = max(0.0, math.floor(context.get_time() / period - 1e-9) * period)
        finally:
            try:
                hw.send_hold(hw_context)
            finally:
                hw.disconnect()
    finally:
        sys.setswitchinterval(switch_interval)
        if gc_enabled:
            gc.enable()
        LoopCpu.restore(previous_cpus)
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    trace = collect_trace(built, n_ticks, failure_time)
    timing = hw.timing  # raw wall-clock records [s] (their own lengths, not one row per tick)
    sends = np.asarray(timing.send_times, dtype=float)
    trace["loop_send_times"] = sends - sends[0] if sends.size else sends
    trace["loop_command_compute"] = np.asarray(timing.command_compute, dtype=float)
    trace["loop_latencies"] = np.asarray(timing.latencies, dtype=float)
    status = hw.status(hw_context)
    faults = trace["hardware_status"][:, HW_STATUS["arm_fault"]].astype(int) if len(trace["t"]) else []
    summary = _summary(
        built,
        theta_used,
        failure_reason,
        failure_time,
        trace,
        wall,
        loop_timing_ms=loop_timing(built, trace),
        frames_rejected=int(status[HW_STATUS["frames_rejected"]]),
        frames_rejected_by_reason=hw.transport.rejected,
        statuses_rejected=int(status[HW_STATUS["statuses_rejected"]]),
        commands_limited=int(status[HW_STATUS["commands_limited"]]),
        hold_commands=int(status[HW_STATUS["hold_commands"]]),
        watchdog_tripped=bool(status[HW_STATUS["watchdog"]] >= 0.5),
        arm_fault_bits=int(np.bitwise_or.reduce(faults)) if len(faults) else 0,
        link_error=hw.link_error,
        transport=hw.config.transport,
    )
    return RunResult(summary, trace)
