"""A run's files: ``summary.json`` (the summary and the scenario's settings), ``trace.npz`` (one
row per tick: t, x_d, x, e, q, v, a, diagnostics and their names, …), the PNG plots, the
animation (``animation.html``, see :mod:`drake_cable.visualization`) and ``manifest.json``.

They are one set (:mod:`drake_cable.output_set`): written beside the run folder and swapped in
as a whole, so a crash, a kill or a full disk leaves the old run or the new one, never a mix.
"""

from __future__ import annotations

from fnmatch import fnmatch
from pathlib import Path

import numpy as np

from drake_cable.config.scenario import Scenario
from drake_cable.output_set import OutputSet, prepare_folder, step
from drake_cable.plotting import plot_run
from drake_cable.run_loop import RunResult
from drake_cable.scenario import scenario_to_dict
from drake_cable.serialization import write_json
from drake_cable.visualization.media import ANIMATION_ERROR_FILE, ANIMATION_FILE, write_run_animation

__all__ = ["RUN_FILES", "SCENARIO_FILE", "is_run_file", "prepare_run_folder", "write_run", "write_run_files"]

#: The scenario file ``drake-cable try`` writes with its run.
SCENARIO_FILE = "scenario.yaml"
#: The files of a run folder (patterns), also those an older drake-cable wrote without a manifest.
RUN_FILES = (
    "summary.json",
    "trace.npz",
    "*.png",
    ANIMATION_FILE,
    "plot_error.txt",
    ANIMATION_ERROR_FILE,
    SCENARIO_FILE,
)


def is_run_file(path: Path) -> bool:
    """A file of a run folder (see ``RUN_FILES``)."""
    return path.is_file() and any(fnmatch(path.name, pattern) for pattern in RUN_FILES)


def prepare_run_folder(out_dir: str | Path) -> Path:
    """Check a run's output folder before the run (see :func:`~drake_cable.output_set.prepare_folder`)."""
    return prepare_folder(out_dir, "run", is_run_file)


def write_run_files(
    result: RunResult, folder: Path, scenario: Scenario | None = None, robot=None, *, animation: bool = True
) -> None:
    """Write summary.json, trace.npz, the plots and (``animation``) animation.html into the new
    folder ``folder`` (part of a set being written). A plot or animation that fails for any
    reason but a file-system one is replaced by plot_error.txt / animation_error.txt."""
    summary = dict(result.summary)
    if scenario is not None:
        summary["settings"] = scenario_to_dict(scenario)
    folder.mkdir(exist_ok=True)
    step("write summary.json")
    write_json(folder / "summary.json", summary)
    step("write trace.npz")
    np.savez_compressed(folder / "trace.npz", **result.trace)
    if robot is not None and len(result.trace["t"]):
        try:
            plot_run(result, robot, scenario, folder)
        except OSError:
            raise  # a full disk is the set's failure, not the plot's
        except Exception as exc:  # noqa: BLE001 - a plot must never lose the results
            step("write plot_error.txt")
            (folder / "plot_error.txt").write_text(f"{type(exc).__name__}: {exc}\n")
        if animation:
            try:
                write_run_animation(result, robot, folder)
            except OSError:
                raise
            except Exception as exc:  # noqa: BLE001 - an animation must never lose the results
                step(f"write {ANIMATION_ERROR_FILE}")
                (folder / ANIMATION_ERROR_FILE).write_text(f"{type(exc).__name__}: {exc}\n")


def write_run(
    result: RunResult,
    out_dir: str | Path,
    scenario: Scenario | None = None,
    robot=None,
    *,
    animation: bool = True,
    extra: dict[str, str] | None = None,
) -> Path:
    """Write the run's files (:func:`write_run_files`) and the text files ``extra`` (name → text,
    e.g. ``try``'s scenario.yaml) as one set replacing ``out_dir`` (created if needed); raises
    :class:`~drake_cable.errors.OutputError` when they cannot be written (the folder then keeps
    its previous run)."""
    with OutputSet(out_dir, "run", legacy=is_run_file) as s:
        for name, text in (extra or {}).items():
            step(f"write {name}")
            (s.path / name).write_text(text, encoding="utf-8")
        write_run_files(result, s.path, scenario, robot, animation=animation)
    return s.out
