"""Run a scenario headless: simulate, detect failures, record the trace, write the outputs.

A run **fails** (it never crashes) when the controller reports an infeasible QP, a solver
failure or a non-finite input; when the plant state becomes non-finite or the simulator
raises; when ‖e‖ (position) exceeds ``simulation.max_tracking_error``; or when the closest
cable-link distance drops below the interference hard limit (the paper "stopped the system
once encountered"). The failure time and reason are recorded and the trace up to it is kept.

Outputs of :func:`run_scenario` with ``out_dir``: ``summary.json``, ``trace.npz`` (t, x_d, x,
e, q, v, a, diagnostics and their names) and PNG plots.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_cable.control.reactive import DIAG, DIAGNOSTICS, OK
from drake_cable.diagram import CableRobotDiagram, build_diagram
from drake_cable.metrics import summarize, tracking_errors
from drake_cable.scenario import Scenario, scenario_to_dict
from drake_cable.serialization import write_json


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


def simulate(
    built: CableRobotDiagram, theta: np.ndarray | None = None, *, progress: bool = False
) -> RunResult:
    """Run ``built``'s scenario once from its initial state (θ from the scenario unless given)."""
    scenario = built.scenario
    robot = built.robot
    duration = scenario.run_duration()
    period = built.period
    n_ticks = max(1, int(round(duration / period)))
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
        try:
            simulator.AdvanceTo(k * period)
        except Exception as exc:  # noqa: BLE001 - any simulator error ends the run as a failure
            failure_reason = f"simulation error: {type(exc).__name__}: {str(exc).splitlines()[0]}"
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
    summary = {
        "scenario": scenario.name,
        "robot": robot.name,
        "success": failure_reason is None,
        "failure_time": failure_time,
        "failure_reason": failure_reason,
        "duration": duration,
        "control_rate_hz": 1.0 / period,
        "theta": [float(x) if math.isfinite(x) else str(x) for x in theta_used],  # "-inf": beta = 0
    }
    summary.update(summarize(robot, trace))
    summary["wall_time_s"] = wall
    simulated = failure_time if failure_time is not None else duration
    summary["real_time_factor"] = simulated / wall if wall > 0 else None
    return RunResult(summary, trace)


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
        if name in ("actuation", "diagnostics"):
            return data[1 : keep + 1].copy()
        return data[:keep].copy()

    state = rows("state")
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
    if "estimator" in logs:
        extra["estimator"] = rows("estimator")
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


def write_run(result: RunResult, out_dir: str | Path, scenario: Scenario | None = None, robot=None) -> Path:
    """Write summary.json, trace.npz and the plots into ``out_dir`` (created if needed)."""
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
    return out


def run_scenario(
    scenario: Scenario | str | Path, out_dir: str | Path | None = None, *, progress: bool = False
) -> RunResult:
    """Build, simulate and (with ``out_dir``) write one scenario run."""
    if not isinstance(scenario, Scenario):
        from drake_cable.scenario import load_scenario

        scenario = load_scenario(scenario)
    built = build_diagram(scenario)
    result = simulate(built, progress=progress)
    if out_dir is not None:
        write_run(result, out_dir, scenario, built.robot)
    return result
