"""Rollouts per second of the ILC executors against the number of workers, and the per-rollout
overhead of each (``drake-cable bench executors``).

The same θs (the first pattern-search poll points of the scenario) run through the serial
executor, a local process pool and Dask (a private local cluster on 127.0.0.1, or an existing
scheduler), with 1, 2, … workers, all in one run so that the figures compare on a shared
machine. Worker start-up and diagram building are left out (once per ILC run): every executor
is started and runs all the θs once untimed, then the timed passes take turns, one pass per
executor in a round, so that a change in the machine's load hits them all alike.

Overhead per rollout [ms] = workers × wall / rollouts − the serial in-process rollout time
(the mean of the serial executor's rollouts as ``RolloutWorker`` times them, measured in the
same run): what a rollout costs a worker beyond the rollout itself. ``outside_ms`` is the part
spent outside the rollout as the worker timed it (transport, scheduling, idle workers waiting
for the last rollout); the rest is the rollout running slower in a worker (cores shared with
the other workers and the parent).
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
    the workers, mean of a pass), ``overhead_ms`` and ``outside_ms`` (module docstring),
    ``speed_up`` (the serial pass's wall over this one's in the same round); all but the
    first two are medians over the rounds. ``same_P`` (every record's outcome and parts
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
    executors = []
    try:
        for kind, w in plans:
            executors.append(make_executor(kind, scenario, w, address if kind == "dask" else None))
            executors[-1].map(thetas)  # warm-up: every worker has built its diagram and run
        walls = np.zeros((len(plans), passes))
        records = [[] for _ in plans]
        for p in range(passes):  # interleaved: a change in the machine's load hits every executor
            for i, ex in enumerate(executors):
                t0 = time.perf_counter()
                records[i] += ex.map(thetas)
                walls[i, p] = time.perf_counter() - t0
    finally:
        for ex in executors:
            ex.close()

    # Per round (pass p of every executor): mean rollout times, as the wall of a pass sums its
    # rollouts; the figures are the medians over the rounds.
    def mean_rollout(recs, p):
        return np.mean([r.wall_time_s for r in recs[p * rollouts : (p + 1) * rollouts]])

    serial = np.array([mean_rollout(records[0], p) for p in range(passes)])
    serial_outcomes = [_outcome(r) for r in records[0]]
    rows = []
    for (kind, _), ex, wall, recs in zip(plans, executors, walls, records):
        w = ex.workers
        per_rollout = wall / rollouts
        in_worker = np.array([mean_rollout(recs, p) for p in range(passes)])
        busy = w * per_rollout  # a worker's wall per rollout, per round
        rows.append(
            {
                "robot": f"{scenario_name} ({scenario.run_duration():g} s)",
                "executor": kind,
                "workers": w,
                "rollouts": f"{passes} x {rollouts}",
                "rollouts_per_s": f"{rollouts / np.median(wall):.3f} ({rollouts / wall.max():.3f}-{rollouts / wall.min():.3f})",
                "ms_per_rollout": (
                    float(np.median(per_rollout) * 1e3),
                    float(np.percentile(per_rollout, 99) * 1e3),
                ),
                "rollout_ms": f"{np.median(in_worker) * 1e3:.0f}",
                "overhead_ms": f"{round(np.median(busy - serial) * 1e3)}",
                "outside_ms": f"{round(np.median(busy - in_worker) * 1e3)}",
                "speed_up": f"{np.median(walls[0] / wall):.2f}x",
                "same_P": "yes" if [_outcome(r) for r in recs] == serial_outcomes else "NO",
            }
        )
    return rows


def _outcome(record) -> tuple:
    """A record's outcome and parts of P, NaN made comparable (P_D is NaN without actuators)."""
    parts = tuple((k, repr(v)) for k, v in sorted(record.parts.items()))
    return (record.success, record.failure_reason, parts)
