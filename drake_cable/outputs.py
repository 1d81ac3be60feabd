"""A run's files: ``summary.json`` (the summary and the scenario's settings), ``trace.npz`` (one
row per tick: t, x_d, x, e, q, v, a, diagnostics and their names, …), the PNG plots and the
animation (``animation.html``, see :mod:`drake_cable.visualization`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_cable.config.scenario import Scenario
from drake_cable.plotting import plot_run
from drake_cable.run_loop import RunResult
from drake_cable.scenario import scenario_to_dict
from drake_cable.serialization import write_json
from drake_cable.visualization.media import ANIMATION_ERROR_FILE, write_run_animation

__all__ = ["write_run"]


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
