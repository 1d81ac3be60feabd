"""``bench ilc``: rollouts per second of the ILC executors on the same θs."""

from __future__ import annotations

import time

from drake_cable.learning.executors import ProcessExecutor, SerialExecutor
from drake_cable.learning.optimizers import make_optimizer
from drake_cable.model.robot import load_robot
from drake_cable.scenario import load_scenario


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
