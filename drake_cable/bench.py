"""Benchmarks behind ``drake-cable bench ...``: medians and p99s of repeated timings.

Timings are wall-clock on a possibly shared machine: always compare two things measured in
the same run, never against a number from elsewhere.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from drake_cable.model.robot import load_robot

ROBOTS = ("bmarm", "spiderarm", "fastkit_planar")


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
    from drake_cable.systems.cable_actuation import CableActuation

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
        rows.append(row)
    return rows


def format_table(rows: list[dict], title: str) -> str:
    """A plain-text table of ``(median, p99)`` µs pairs."""
    keys = [k for k in rows[0] if k != "robot"]
    header = ["robot"] + [f"{k} p50 / p99 [µs]" for k in keys]
    lines = [title, " | ".join(header), " | ".join("---" for _ in header)]
    for r in rows:
        cells = [r["robot"]]
        for k in keys:
            v = r[k]
            cells.append(f"{v[0]:.1f} / {v[1]:.1f}" if isinstance(v, tuple) else str(v))
        lines.append(" | ".join(cells))
    return "\n".join(lines)
