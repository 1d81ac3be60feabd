"""The files the command line writes: a robot's picture and page (``drake-cable show``) and a
run's animation (``animation.html`` in every run folder, written by ``runner.write_run``)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from drake_cable.errors import DrakeCableError
from drake_cable.visualization.html import robot_document, run_document, write_html
from drake_cable.visualization.picture import render_robot_png
from drake_cable.visualization.run_frames import MAX_FPS, run_frames
from drake_cable.visualization.scene import robot_geometry, robot_layout

#: The animation's file name in a run folder, and the file that replaces it when it fails.
ANIMATION_FILE = "animation.html"
ANIMATION_ERROR_FILE = "animation_error.txt"


def pose_of(robot, q=None) -> np.ndarray:
    """q (model order) checked against the robot, or its q_initial."""
    if q is None:
        return robot.q_initial.copy()
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (robot.n,):
        names = ", ".join(robot.coordinate_names)
        raise DrakeCableError(f"{robot.name}: --q needs {robot.n} values ({names}), got {q.size}")
    return q


def show_robot(robot, out_dir, q=None, *, png: bool = True, html: bool = True) -> list[Path]:
    """Write ``<name>.png`` (picture) and ``<name>.html`` (interactive scene) of ``robot`` at q
    (default q_initial) into ``out_dir``; returns the paths written."""

    q = pose_of(robot, q)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    layout = robot_layout(robot)
    geometry = robot_geometry(robot, layout, q)
    subtitle = "q = [" + ", ".join(f"{v:.3g}" for v in q) + "]"
    written = []
    if png:
        written.append(render_robot_png(layout, geometry, out / f"{robot.name}.png", subtitle=subtitle))
    if html:
        document = robot_document(layout, geometry, subtitle=subtitle)
        written.append(write_html(document, out / f"{robot.name}.html"))
    return written


def write_run_animation(result, robot, out_dir, *, max_fps: float = MAX_FPS) -> Path | None:
    """Write ``animation.html`` of a run (a ``RunResult``) into ``out_dir``; None for an empty
    trace."""
    trace, summary = result.trace, result.summary
    if not len(trace["t"]):
        return None
    out = Path(out_dir)
    (out / ANIMATION_ERROR_FILE).unlink(missing_ok=True)  # from an earlier run into this folder
    layout = robot_layout(robot)
    frames = run_frames(robot, layout, trace, summary, max_fps=max_fps)
    if frames.success:
        subtitle = f"{robot.name}, {frames.duration:.2f} s, success"
    else:
        subtitle = f"{robot.name}, failed at t = {frames.failure_time:.2f} s of {frames.planned_duration:g} s"
    title = f"{summary.get('scenario', 'run')}"
    return write_html(run_document(layout, frames, title=title, subtitle=subtitle), out / ANIMATION_FILE)


def iframe_html(page: str | Path, height_px: int = 560) -> str:
    """An <iframe> holding a written page (its whole text in ``srcdoc``), for
    ``IPython.display.HTML`` in a notebook: the page plays inline, needing no file server."""
    text = Path(page).read_text(encoding="utf-8")
    return (
        f'<iframe srcdoc="{html.escape(text, quote=True)}" title="{html.escape(Path(page).name)}" '
        f'style="width: 100%; height: {int(height_px)}px; border: 1px solid #cfd8dc;"></iframe>'
    )
