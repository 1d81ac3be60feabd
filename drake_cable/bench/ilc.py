"""``bench ilc``: rollouts per second of the ILC executors on the same θs."""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from drake_cable.errors import DrakeCableError, InputError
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


#: Run by each version's interpreter (``python -c``), so it uses only names both versions have
#: (74e712c and today): the scenario by name, the first pattern-search poll points as θs, the
#: serial executor after one warm-up rollout. Prints one JSON line: the wall time and each
#: rollout's performance parts P_E, P_C, P_D (P is their weighted sum, eq. of the ILC cost).
_VERSION_SCRIPT = r"""
import json, sys, time
from drake_cable.learning.executors import SerialExecutor
from drake_cable.model.robot import load_robot
from drake_cable.scenario import load_scenario
try:
    from drake_cable.learning.optimizers import make_optimizer
except ImportError:  # 74e712c
    from drake_cable.learning.ilc import _make_optimizer as make_optimizer
name, rollouts, duration = sys.argv[1], int(sys.argv[2]), sys.argv[3]
scenario = load_scenario(name)
if duration:
    scenario.duration = float(duration)
n = load_robot(scenario.robot_path()).n
lower, upper = scenario.ilc.bounds(n)
thetas = make_optimizer(scenario.ilc, scenario.theta0(n), lower, upper).ask()[:rollouts]
ex = SerialExecutor(scenario)
ex.map(thetas[:1])
t0 = time.perf_counter()
records = ex.map(thetas)
wall = time.perf_counter() - t0
parts = [r["parts"] if isinstance(r, dict) else r.parts for r in records]
P = [[repr(float(p[k])) for k in ("E", "C", "D")] for p in parts]
print(json.dumps({"wall_s": wall, "rollouts": len(records), "P": P}))
"""


def baseline_python(baseline: Path) -> Path:
    """The interpreter of a baseline checkout: ``BASELINE/.venv/bin/python``."""
    python = Path(baseline) / ".venv" / "bin" / "python"
    if not python.exists():
        raise InputError(
            str(baseline),
            "",
            f"no .venv/bin/python; make one: python3 -m venv {baseline}/.venv && "
            f"{baseline}/.venv/bin/pip install -e {baseline}",
        )
    return python


def _timed_version(python: Path, cwd: Path, scenario_name: str, rollouts: int, duration) -> dict:
    done = subprocess.run(
        [
            str(python),
            "-c",
            _VERSION_SCRIPT,
            scenario_name,
            str(rollouts),
            "" if duration is None else str(duration),
        ],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise DrakeCableError(f"{python}: the rollouts failed (exit {done.returncode}): {tail}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def bench_ilc_against(
    baseline: Path,
    scenario_name: str = "spiderarm_rose_ilc",
    rollouts: int = 8,
    passes: int = 3,
    duration=None,
) -> list[dict]:
    """ILC rollouts per worker of this code against a baseline checkout (e.g. commit 74e712c in a
    worktree with its own ``.venv``), side by side: the same scenario (each version's own file),
    the same θs (the first pattern-search poll points), the serial executor, ``passes`` runs of
    each version alternated (new, old, new, old, …) so that the machine's load falls on both;
    diagram building and start-up excluded. Rows: one per version (median and range of s per
    rollout over the passes), the speed-up (old ÷ new, median of the per-pass ratios), whether
    every rollout's performance parts P_E, P_C, P_D agreed bit for bit across all passes of both
    versions (``same_P``), whether each version's passes did (``repeatable``), and the largest
    relative difference of a part between the versions (``P_vs_baseline``: the arithmetic's
    order changed in between, e.g. the tick's hand-written loops, when it is not bit-identical)."""
    if rollouts < 1 or passes < 1:
        raise ValueError("bench ilc: rollouts and passes must be at least 1")
    here = Path(__file__).resolve().parents[2]
    versions = {
        "this code": (Path(sys.executable), here),
        f"baseline {baseline}": (baseline_python(baseline), Path(baseline)),
    }
    runs = {label: [] for label in versions}
    for _ in range(passes):
        for label, (python, cwd) in versions.items():
            runs[label].append(_timed_version(python, cwd, scenario_name, rollouts, duration))
    new, old = runs.values()
    per_rollout = {label: [r["wall_s"] / r["rollouts"] for r in rs] for label, rs in runs.items()}
    ratios = sorted(o["wall_s"] / n["wall_s"] for n, o in zip(new, old))
    same_P = all(r["P"] == new[0]["P"] for r in new + old)  # every pass of both versions alike
    repeatable = all(r["P"] == rs[0]["P"] for rs in runs.values() for r in rs)
    deviation = _largest_relative_difference(new[0]["P"], old[0]["P"])
    rows = []
    for label, values in per_rollout.items():
        rows.append(
            {
                "robot": scenario_name if duration is None else f"{scenario_name} ({duration:g} s)",
                "version": label,
                "rollouts": f"{passes} x {rollouts}",
                "s_per_rollout": f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})",
                "speed_up": f"{statistics.median(ratios):.2f}x ({ratios[0]:.2f}-{ratios[-1]:.2f})"
                if label == "this code"
                else "1 (baseline)",
                "same_P": "yes" if same_P else "NO",
                "repeatable": "yes" if repeatable else "NO",
                "P_vs_baseline": "bit-identical" if deviation == 0.0 else f"{deviation:.1e} relative",
            }
        )
    return rows


def _largest_relative_difference(P_new, P_old) -> float:
    """max |P_new − P_old| / max(|P_old|, 1e-300) over the rollouts' parts (exact repr strings)."""
    worst = 0.0
    for new_parts, old_parts in zip(P_new, P_old):
        for a, b in zip(new_parts, old_parts):
            x, y = float(a), float(b)
            if x != y:
                worst = max(worst, abs(x - y) / max(abs(y), 1e-300))
    return worst
