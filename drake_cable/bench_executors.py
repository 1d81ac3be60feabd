"""Rollouts per second of the ILC executors against the number of workers, and the per-rollout
overhead of each (``drake-cable bench executors``).

The same θs (the first pattern-search poll points of the scenario) run through the serial
executor, a local process pool and Dask (a private local cluster on 127.0.0.1, or an existing
scheduler), with 1, 2, … workers, all in one run so that the figures compare on a shared
machine. Worker start-up and diagram building are left out (once per ILC run): each executor
first runs all the θs once untimed, then ``passes`` timed times.

Overhead per rollout [ms] = workers × wall / rollouts − the serial in-process rollout time (the
median of the serial executor's rollouts, measured in the same run): what a rollout costs a
worker beyond the rollout itself. ``outside_ms`` is the part spent outside the rollout as the
worker timed it (transport, scheduling, idle workers waiting for the last rollout); the rest
is the rollout running slower in a worker (cores shared with the other workers and the
parent).
"""

from __future__ import annotations

import time

import numpy as np

from drake_cable.learning.executors import make_executor
from drake_cable.learning.optimizers import make_optimizer
from drake_cable.model.robot import load_robot
from drake_cable.scenario import load_scenario

__all__ = ["bench_executors"]


def bench_executors(
    scenario_name: str = "spiderarm_rose_ilc",
    rollouts: int = 8,
    workers=(1, 2),
    passes: int = 3,
    duration: float | None = None,
    address: str | None = None,
) -> list[dict]:
    """One row per executor and worker count (serial: one worker only), in that order.

    Args:
        scenario_name: a scenario with an ``ilc`` section (its θ₀ and bounds give the θs).
        rollouts: θs per pass (repeated from the poll points if there are fewer).
        workers: the worker counts of the process pool and of Dask.
        passes: timed passes over the θs per executor (after one untimed pass).
        duration: shorten the rollouts [s].
        address: Dask: an existing scheduler (``tcp://host:port``); None: a private local
            cluster of the row's worker count.

    Row fields: ``rollouts_per_s`` (median pass, and the range over passes), ``ms_per_rollout``
    (wall / rollouts, p50 / p99 over passes), ``rollout_ms`` (the rollouts' own time inside
    the workers, median), ``overhead_ms`` and ``outside_ms`` (module docstring), ``speed_up``
    (rollouts/s over the serial executor's) and ``same_P`` (every record's outcome and parts
    of P equal the serial executor's, bit for bit).
    """
    if rollouts < 1 or passes < 1:
        raise ValueError(f"rollouts and passes must be >= 1, got {rollouts} and {passes}")
    scenario = load_scenario(scenario_name)
    if duration is not None:
        scenario.duration = duration
    n = load_robot(scenario.robot_path()).n
    lower, upper = scenario.ilc.bounds(n)
    points = make_optimizer(scenario.ilc, scenario.theta0(n), lower, upper).ask()
    thetas = [points[i % len(points)] for i in range(rollouts)]
    plans = [("serial", 1)] + [(kind, w) for kind in ("process", "dask") for w in workers]
    measured = []
    for kind, w in plans:
        ex = make_executor(kind, scenario, w, address if kind == "dask" else None)
        try:
            ex.map(thetas)  # warm-up: every worker has built its diagram and run
            walls, records = [], []
            for _ in range(passes):
                t0 = time.perf_counter()
                records += ex.map(thetas)
                walls.append(time.perf_counter() - t0)
        finally:
            ex.close()
        measured.append((kind, ex.workers, np.array(walls), records))
    serial_rollout = float(np.median([r.wall_time_s for r in measured[0][3]]))
    serial_outcomes = [_outcome(r) for r in measured[0][3]]
    rows = []
    for kind, w, walls, records in measured:
        per_rollout = walls / rollouts
        in_worker = float(np.median([r.wall_time_s for r in records]))
        rows.append(
            {
                "robot": f"{scenario_name} ({scenario.run_duration():g} s)",
                "executor": kind,
                "workers": w,
                "rollouts": f"{passes} x {rollouts}",
                "rollouts_per_s": f"{rollouts / np.median(walls):.3f} ({rollouts / walls.max():.3f}-{rollouts / walls.min():.3f})",
                "ms_per_rollout": (
                    float(np.median(per_rollout) * 1e3),
                    float(np.percentile(per_rollout, 99) * 1e3),
                ),
                "rollout_ms": f"{in_worker * 1e3:.0f}",
                "overhead_ms": f"{round((w * np.median(per_rollout) - serial_rollout) * 1e3)}",
                "outside_ms": f"{round((w * np.median(per_rollout) - in_worker) * 1e3)}",
                "speed_up": f"{np.median(measured[0][2]) / np.median(walls):.2f}x",
                "same_P": "yes" if [_outcome(r) for r in records] == serial_outcomes else "NO",
            }
        )
    return rows


def _outcome(record) -> tuple:
    """A record's outcome and parts of P, NaN made comparable (P_D is NaN without actuators)."""
    parts = tuple((k, repr(v)) for k, v in sorted(record.parts.items()))
    return (record.success, record.failure_reason, parts)
