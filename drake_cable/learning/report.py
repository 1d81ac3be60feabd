"""The outputs of an ILC run: ``checkpoint.json`` and ``history.csv`` (after every iteration),
then ``ilc.json``, the θ₀ and best rollouts' traces (``rollout_theta0/``, ``rollout_best/``) and
the plots (P over iterations, θ over iterations, tracking error and δ_min before/after, cable
forces before/after). Each function writes into a folder of a set being written
(:mod:`drake_cable.output_set`; :mod:`drake_cable.learning.ilc` opens the sets)."""

from __future__ import annotations

import math
from fnmatch import fnmatch
from pathlib import Path

import numpy as np

from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.learning.checkpoint import Checkpoint
from drake_cable.learning.performance import Normalizer, phase_weights, score
from drake_cable.learning.records import RolloutRecord
from drake_cable.learning.rollout import RolloutWorker
from drake_cable.output_set import step
from drake_cable.outputs import is_run_file, write_run_files
from drake_cable.plotting import new_figure, save_figure
from drake_cable.run_loop import RunResult
from drake_cable.scenario import scenario_to_dict
from drake_cable.serialization import json_safe, write_json

__all__ = ["ILC_FILES", "history_csv", "is_ilc_file", "replay", "write_outputs", "write_state"]

#: The files and folders of an ILC folder (patterns; ``*.tmp`` an older drake-cable's leftovers).
ILC_FILES = (
    "checkpoint.json",
    "history.csv",
    "ilc.json",
    "*.png",
    "plot_error.txt",
    "*.json.tmp",
    "*.csv.tmp",
)
ROLLOUT_FOLDERS = ("rollout_theta0", "rollout_best")


def is_ilc_file(path: Path) -> bool:
    """A file or folder of an ILC folder (``ILC_FILES``, the rollout folders of run files)."""
    if path.is_dir():
        return path.name in ROLLOUT_FOLDERS and all(is_run_file(p) for p in path.iterdir())
    return path.is_file() and any(fnmatch(path.name, pattern) for pattern in ILC_FILES)


_HEADER = [
    "phase",
    "iteration",
    "index",
    "P",
    "P_E",
    "P_C",
    "P_D",
    "success",
    "failure_reason",
    "wall_time_s",
]


def history_csv(records: list[RolloutRecord], n: int) -> str:
    """One row per rollout: phase, iteration, index, P and its parts, success, θ components."""
    theta_cols = [f"theta_{i}" for i in range(n + 2)]
    lines = [",".join(_HEADER + theta_cols)]
    for r in records:
        reason = (r.failure_reason or "").replace(",", ";").replace("\n", " ")
        row = [
            r.phase,
            str(r.iteration),
            str(r.index),
            repr(float(r.P)),
            *(repr(float(r.parts[k])) for k in ("E", "C", "D")),
            str(bool(r.success)).lower(),
            f'"{reason}"' if reason else "",
            f"{r.wall_time_s:.4f}",
            *(repr(float(x)) for x in r.theta),
        ]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def write_state(folder: Path, state: Checkpoint, n: int) -> None:
    """history.csv and checkpoint.json of ``state`` into ``folder``."""
    step("write history.csv")
    (folder / "history.csv").write_text(history_csv(state.records, n))
    step("write checkpoint.json")
    (folder / "checkpoint.json").write_text(state.to_json())


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


def replay(scenario, state: Checkpoint, theta0: np.ndarray) -> tuple[dict, object]:
    """({"theta0": record, "best": record}, robot): θ₀ and the best θ run again with traces."""
    main = [r for r in state.records if r.phase == "main"]
    best = min(main, key=lambda r: (r.P, len(main)), default=None)
    best_theta = np.asarray(best.theta) if best is not None and math.isfinite(best.P) else theta0
    worker = RolloutWorker(scenario)
    replays = {"theta0": worker.run(theta0, keep_trace=True), "best": worker.run(best_theta, keep_trace=True)}
    return replays, worker.robot


def write_outputs(
    out: Path,
    scenario,
    state: Checkpoint,
    theta0: np.ndarray,
    replays: dict,
    robot,
    settings,
    executor: str,
    workers: int,
    animation: bool = True,
) -> dict:
    """Write the replays (:func:`replay`) into ``out``/rollout_*, then ilc.json, the plots and
    (``animation``) the best rollout's animation.html; returns the report (ilc.json's content)."""
    best_theta = np.asarray(replays["best"].theta)
    for name, rec in replays.items():
        run = RunResult(rec.full_summary, rec.trace)
        write_run_files(run, out / f"rollout_{name}", scenario, robot, animation=animation and name == "best")
    normalizer = Normalizer.from_state_dict(state.normalizer)
    if settings.performance.normalization == "separate":
        normalizer = Normalizer("separate", normalizer.parts, dict(state.pre_minima))
    weights = phase_weights(settings, normalizer.parts, "main")
    P0 = score(replays["theta0"].parts, replays["theta0"].success, weights, normalizer)
    P_best = score(replays["best"].parts, replays["best"].success, weights, normalizer)
    main_iters = [it for it in state.iterations if it["phase"] == "main"]
    total = len(state.records)
    report = {
        "scenario": scenario.name,
        "settings": scenario_to_dict(scenario),
        "theta0": theta0.tolist(),
        "P_theta0": _finite(P0),
        "best_theta": best_theta.tolist(),
        "best_P": _finite(P_best),
        "P_reduction": _finite(1.0 - P_best / P0) if P0 and math.isfinite(P0) else None,
        "P_per_iteration": [_finite(it["best_P"]) for it in main_iters],
        "evaluations_per_iteration": [it["evaluations"] for it in main_iters],
        "theta_per_iteration": [it["best_theta"] for it in main_iters],
        "total_rollouts": total,
        "failed_rollouts": sum(1 for r in state.records if not r.success),
        "wall_time_s": state.wall_time_s,
        "rollouts_per_second": total / state.wall_time_s if state.wall_time_s > 0 else None,
        "executor": executor,
        "workers": workers,
        "normalization": normalizer.state_dict(),
        "parts_theta0": replays["theta0"].parts,
        "parts_best": replays["best"].parts,
        "summary_theta0": replays["theta0"].summary | {"success": replays["theta0"].success},
        "summary_best": replays["best"].summary | {"success": replays["best"].success},
        "phases": state.phases,
    }
    step("write ilc.json")
    write_json(out / "ilc.json", report)
    report = json_safe(report)
    try:
        plot_ilc(out, state, replays, robot, scenario, main_iters)
    except OSError:
        raise  # a full disk is the set's failure, not the plot's
    except Exception as exc:  # noqa: BLE001 - plots never lose results
        step("write plot_error.txt")
        (out / "plot_error.txt").write_text(f"{type(exc).__name__}: {exc}\n")
    return report


def plot_ilc(out: Path, state: Checkpoint, replays, robot, scenario, main_iters) -> None:
    main = [r for r in state.records if r.phase == "main"]
    fig, ax = new_figure(figsize=(7, 3.5))
    its = [r.iteration for r in main]
    Ps = [r.P if math.isfinite(r.P) else np.nan for r in main]
    ax.plot(its, Ps, ".", color="0.6", ms=3, label="rollouts")
    ax.plot([it["iteration"] for it in main_iters], [it["best_P"] for it in main_iters], "o-", label="best P")
    ax.set_xlabel("ILC iteration")
    ax.set_ylabel("P(θ)")
    ax.set_title(f"{scenario.name}: trajectory performance")
    ax.legend()
    save_figure(fig, out / "P_over_iterations.png")

    fig, ax = new_figure(figsize=(7, 3.5))
    thetas = np.array([it["best_theta"] for it in main_iters])
    n = robot.n
    labels = [f"d{i + 1}" for i in range(n)] + ["ln α", "ln β"]
    for j in range(thetas.shape[1]):
        ax.plot([it["iteration"] for it in main_iters], thetas[:, j], "-", label=labels[j])
    ax.set_xlabel("ILC iteration")
    ax.set_ylabel("θ (best so far)")
    ax.legend(ncol=4, fontsize=7)
    ax.set_title(f"{scenario.name}: θ components")
    save_figure(fig, out / "theta_over_iterations.png")

    interference = scenario.controller.interference.enabled
    rows = 2 if interference else 1
    fig, axes = new_figure(rows, 1, figsize=(7, 3 * rows), squeeze=False)
    for name, style in (("theta0", "--"), ("best", "-")):
        tr = replays[name].trace
        e = tr["e"][:, robot.operational_space.position_rows]
        axes[0, 0].plot(
            tr["t"], np.linalg.norm(e, axis=1) * 1e3, style, label="θ₀" if name == "theta0" else "θ*"
        )
        if interference:
            axes[1, 0].plot(
                tr["t"],
                ControllerDiagnostics(tr["diagnostics"].T).delta_min,
                style,
                label="θ₀" if name == "theta0" else "θ*",
            )
    axes[0, 0].set_ylabel("‖e‖ [mm]")
    axes[0, 0].legend()
    axes[0, 0].set_title(f"{scenario.name}: before (θ₀) and after (θ*) ILC")
    if interference:
        cfg = scenario.controller.interference
        axes[1, 0].axhline(cfg.buffer, color="gray", ls="--", lw=1)
        axes[1, 0].axhline(cfg.hard_limit, color="k", lw=1)
        axes[1, 0].set_ylabel("δ_min [m]")
        axes[1, 0].legend()
    axes[-1, 0].set_xlabel("t [s]")
    save_figure(fig, out / "tracking_before_after.png")

    fig, ax = new_figure(figsize=(7, 3.5))
    for name, style in (("theta0", "--"), ("best", "-")):
        tr = replays[name].trace
        ax.plot(
            tr["t"],
            np.linalg.norm(tr["a"][:, : robot.m], axis=1),
            style,
            label="θ₀" if name == "theta0" else "θ*",
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖f‖ [N]")
    ax.legend()
    ax.set_title(f"{scenario.name}: cable force norm before and after ILC")
    save_figure(fig, out / "cable_forces_before_after.png")
