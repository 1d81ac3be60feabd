"""Benchmarks behind ``drake-cable bench ...``: medians and p99s of repeated timings.

Timings are wall-clock on a possibly shared machine: always compare two things measured in
the same run, never against a number from elsewhere.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_cable.closed_loop import build_closed_loop
from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.learning.executors import ProcessExecutor, SerialExecutor
from drake_cable.learning.optimizers import make_optimizer
from drake_cable.model.robot import load_robot
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.run_loop import simulate
from drake_cable.runner import run_with_emulator
from drake_cable.scenario import load_scenario
from drake_cable.systems.cable_actuation import CableActuation
from drake_cable.systems.robot_plant import add_cable_robot

ROBOTS = ("bmarm", "spiderarm", "fastkit_planar")


def loop_speed_figure() -> float:
    """Seconds for 10 M Python additions: the machine's speed under its current load, printed
    beside absolute times so that readers can compare machines."""
    t0 = time.perf_counter()
    s = 0
    for i in range(10_000_000):
        s += i
    return time.perf_counter() - t0


def time_calls(fn: Callable[[int], object], repeats: int, warmup: int = 50) -> np.ndarray:
    """Seconds per call of ``fn(i)`` over ``repeats`` calls (after ``warmup`` calls)."""
    for i in range(warmup):
        fn(i)
    out = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn(i)
        out[i] = time.perf_counter() - t0
    return out


def stats_us(samples_s: np.ndarray) -> tuple[float, float]:
    """(median, p99) in microseconds."""
    return float(np.median(samples_s) * 1e6), float(np.percentile(samples_s, 99) * 1e6)


def _random_states(robot, count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = robot.q_initial + 0.02 * rng.standard_normal((count, robot.n))
    v = 0.1 * rng.standard_normal((count, robot.n))
    return q, v


def bench_model(robots=ROBOTS, repeats: int = 2000) -> list[dict]:
    """Time one control tick's model terms (``CableRobot.tick_terms``) and one evaluation of
    the cable force system in both force modes, per robot, at distinct random states."""

    rows = []
    for name in robots:
        robot = load_robot(name)
        q, v = _random_states(robot, repeats + 50)
        tick = time_calls(lambda i: robot.tick_terms(q[i], v[i]), repeats)
        row = {"robot": name, "tick_terms": stats_us(tick)}
        a = np.concatenate([np.full(robot.m, 20.0), np.zeros(robot.p)])
        for mode in ("spatial", "generalized"):
            system = CableActuation(robot, force_mode=mode)
            ctx = system.CreateDefaultContext()
            system.GetInputPort("actuation").FixValue(ctx, a)
            state_port = system.GetInputPort("plant_state")
            out = system.GetOutputPort("spatial_forces" if mode == "spatial" else "generalized_forces")
            x = np.hstack([q, v])

            def call(i, ctx=ctx, state_port=state_port, out=out):
                state_port.FixValue(ctx, x[i])
                out.Eval(ctx)

            row[f"cable_force_{mode}"] = stats_us(time_calls(call, repeats))
        for mode in ("spatial", "generalized"):
            row[f"plant_step_{mode}"] = stats_us(
                _plant_step_times(robot, mode, chunks=max(repeats // 100, 5))
            )
        rows.append(row)
    return rows


def _plant_step_times(robot, force_mode: str, chunks: int, steps: int = 100) -> np.ndarray:
    """Seconds per 1 ms RK2 step of the simulated plant with its cable system (the scenarios'
    integration), held at the static actuation of q_initial: ``chunks`` samples, each the
    mean over ``steps`` steps."""

    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot, force_mode=force_mode)
    source = builder.AddSystem(ConstantVectorSource(minimum_norm_actuation(robot, robot.q_initial)))
    builder.Connect(source.get_output_port(), systems.actuation.GetInputPort("actuation"))
    simulator = Simulator(builder.Build())
    config = SimulatorConfig(integration_scheme="runge_kutta2", max_step_size=1e-3, use_error_control=False)
    ApplySimulatorConfig(config, simulator)
    plant_context = systems.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    systems.plant.SetPositions(plant_context, robot.info.to_drake_q(robot.q_initial))
    simulator.Initialize()
    simulator.AdvanceTo(0.05)  # warm-up
    out = np.empty(chunks)
    for i in range(chunks):
        t_end = simulator.get_context().get_time() + steps * 1e-3
        t0 = time.perf_counter()
        simulator.AdvanceTo(t_end)
        out[i] = (time.perf_counter() - t0) / steps
    return out


def format_table(rows: list[dict], title: str, unit: str = "µs") -> str:
    """A plain-text (markdown) table; tuple cells are (median, p99) pairs."""
    keys = [k for k in rows[0] if k != "robot"]
    header = ["robot"] + [f"{k} p50 / p99 [{unit}]" if isinstance(rows[0][k], tuple) else k for k in keys]
    lines = [title, " | ".join(header), " | ".join("---" for _ in header)]
    for r in rows:
        cells = [r["robot"]]
        for k in keys:
            v = r[k]
            cells.append(f"{v[0]:.3g} / {v[1]:.3g}" if isinstance(v, tuple) else str(v))
        lines.append(" | ".join(cells))
    return "\n".join(lines)


#: Scenarios with every avoidance term of each robot on (Table III rows 3-5).
CONTROLLER_SCENARIOS = {
    "bmarm": "bmarm_star_twisted_avoid",
    "spiderarm": "spiderarm_rose",
    "fastkit_planar": "fastkit_helix",
}


def bench_controller(repeats: int = 1, duration: float | None = None) -> list[dict]:
    """Per robot: controller tick time and QP solve time (p50 / p99 over all ticks of the
    runs) and the real-time factor of a full run (best of ``repeats``), all avoidance terms on."""

    rows = []
    for robot, name in CONTROLLER_SCENARIOS.items():
        scenario = load_scenario(name)
        if duration is not None:
            scenario.duration = duration
        built = build_closed_loop(scenario)
        ticks, solves, rtf, wall = [], [], [], []
        for _ in range(repeats):
            result = simulate(built)
            d = result.trace["diagnostics"]
            ticks.append(ControllerDiagnostics(d.T).tick_time)
            solves.append(ControllerDiagnostics(d.T).solve_time)
            rtf.append(result.summary["real_time_factor"])
            wall.append(result.summary["wall_time_s"])
        tick = np.concatenate(ticks)
        solve = np.concatenate(solves)
        rows.append(
            {
                "robot": robot,
                "scenario": f"{name} ({scenario.run_duration():g} s, {scenario.controller.rate_hz:g} Hz)",
                "tick_ms": (float(np.median(tick) * 1e3), float(np.percentile(tick, 99) * 1e3)),
                "qp_solve_ms": (float(np.median(solve) * 1e3), float(np.percentile(solve, 99) * 1e3)),
                "real_time_factor": f"{max(rtf):.1f}x (wall {min(wall):.2f} s)",
            }
        )
    return rows


def bench_ilc(
    scenario_name: str = "spiderarm_rose_ilc", rollouts: int = 8, workers=(1, 2), duration=None
) -> list[dict]:
    """Rollouts per second of the ILC executors on the same θs (the first pattern-search poll
    points), measured in one run: the serial executor and a process pool per worker count.
    Diagram building and worker start-up are excluded (they happen once per ILC run)."""

    scenario = load_scenario(scenario_name)
    if duration is not None:
        scenario.duration = duration
    n = load_robot(scenario.robot_path()).n
    lower, upper = scenario.ilc.bounds(n)
    opt = make_optimizer(scenario.ilc, scenario.theta0(n), lower, upper)
    thetas = opt.ask()[:rollouts]
    rows = []
    for w in workers:
        ex = SerialExecutor(scenario) if w == 1 else ProcessExecutor(scenario, w)
        try:
            ex.map(thetas[: max(w, 1)])  # warm-up: every worker has built and run once
            t0 = time.perf_counter()
            records = ex.map(thetas)
            wall = time.perf_counter() - t0
        finally:
            ex.close()
        rows.append(
            {
                "robot": f"{scenario_name} ({scenario.run_duration():g} s)",
                "executor": ex.name,
                "workers": w,
                "rollouts": len(records),
                "wall_s": f"{wall:.2f}",
                "rollouts_per_s": f"{len(records) / wall:.3f}",
                "s_per_rollout": f"{wall / len(records):.2f}",
            }
        )
    base = float(rows[0]["rollouts_per_s"])
    for row in rows:
        row["speed_up"] = f"{float(row['rollouts_per_s']) / base:.2f}x"
    return rows


def bench_hardware(repeats: int = 1, duration: float | None = None, helix_10s: bool = False) -> list[dict]:
    """The hardware loop in real time against the emulated arm in a child process (serial pty):
    per run, the controller's tick, the command latency and the period jitter (p50 / p99 [ms]),
    deadline misses, the loop process's CPU share, the emulator's achieved status rate and the
    outcome. ``helix_10s``: the 10 s helix of ``bmarm_helix_ilc``'s pace (else the shipped 20 s
    one); ``duration`` shortens the run."""

    rows = []
    for i in range(repeats):
        scenario = load_scenario("bmarm_helix_hardware")
        if helix_10s:
            scenario.trajectory.duration = 10.0
        if duration is not None:
            scenario.duration = duration
        result, stats = run_with_emulator(scenario, None)
        s = result.summary
        lt = s["loop_timing_ms"]

        def pair(key, lt=lt):
            p50, p99 = lt[f"{key}_p50"], lt[f"{key}_p99"]
            return (float("nan") if p50 is None else p50, float("nan") if p99 is None else p99)

        rows.append(
            {
                "robot": f"bmarm helix {scenario.trajectory.duration:g} s, run {i + 1} ({scenario.run_duration():g} s)",
                "tick": pair("tick"),
                "latency": pair("latency"),
                "period_jitter": pair("period_jitter"),
                "deadline_misses": f"{lt['deadline_misses']} / {lt['commands_sent']}",
                "loop_cpu": "n/a" if lt["cpu_share"] is None else f"{lt['cpu_share'] * 100:.0f} %",
                "status_rate_hz": f"{stats.status_rate_hz:.0f}",
                "outcome": "success" if s["success"] else f"FAILED at {s['failure_time']:.2f} s",
                "max_error_mm": f"{s['max_tracking_error'] * 1e3:.1f}"
                if s.get("max_tracking_error")
                else "n/a",
                "priority": s.get("loop_priority", "n/a"),
            }
        )
    return rows
