"""PNG plots of a run (matplotlib, Agg backend, no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.output_set import step


def new_figure(rows: int = 1, cols: int = 1, *, figsize=None, sharex=False, squeeze=True):
    """(figure, axes) on the Agg canvas, without pyplot: the caller's (e.g. a notebook's)
    matplotlib backend and pyplot state are left alone."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, sharex=sharex, squeeze=squeeze)


#: Margins of a figure's column of axes [inches]: room for the y tick labels and label (left), the
#: x tick labels and label (bottom), a title (top), and between two axes (with and without x tick
#: labels between them).
MARGINS_IN = {"left": 0.95, "right": 0.2, "bottom": 0.55, "top": 0.4, "top_untitled": 0.15}
GAP_IN = {"labelled": 0.5, "shared": 0.15}


def lay_out(fig) -> None:
    """Place the figure's column of axes by fixed margins in inches (:data:`MARGINS_IN`).

    Measured: about 2.7x cheaper than ``tight_layout``, which renders every text once more to
    measure it, and the plots of a run are a fair part of its wall time."""
    w, h = fig.get_size_inches()
    axes = fig.axes
    top = MARGINS_IN["top"] if axes and axes[0].get_title() else MARGINS_IN["top_untitled"]
    inner = axes[:-1]
    labelled = any(t.get_visible() for ax in inner for t in ax.get_xticklabels()) or any(
        ax.get_xlabel() for ax in inner
    )
    gap = GAP_IN["labelled" if labelled else "shared"]
    rows = max(len(axes), 1)
    height = (h - top - MARGINS_IN["bottom"] - gap * (rows - 1)) / rows
    fig.subplots_adjust(
        left=MARGINS_IN["left"] / w,
        right=1 - MARGINS_IN["right"] / w,
        bottom=MARGINS_IN["bottom"] / h,
        top=1 - top / h,
        hspace=gap / max(height, 1e-3),
    )


def save_figure(fig, path: Path) -> Path:
    """Lay out (:func:`lay_out`) and write a figure as PNG."""
    step(f"write {Path(path).name}")
    lay_out(fig)
    fig.savefig(path, dpi=110)
    return path


def _failure_line(ax, summary):
    if summary.get("failure_time") is not None:
        ax.axvline(summary["failure_time"], color="r", ls=":", lw=1, label="failure")


def plot_run(result, robot, scenario, out_dir: str | Path) -> list[Path]:
    """Write tracking.png, joints.png, actuation.png, manipulability.png and, when the
    interference avoidance is on, interference.png. Returns the paths written."""
    out = Path(out_dir)
    tr = result.trace
    t = tr["t"]
    summary = result.summary
    title = f"{summary.get('scenario', '')} ({robot.name})"
    written = []

    r = robot.r
    fig, axes = new_figure(r + 1, 1, figsize=(8, 1.6 * (r + 1)), sharex=True)
    for i in range(r):
        ax = axes[i]
        ax.plot(t, tr["x_d"][:, i], "k--", lw=1, label="reference")
        ax.plot(t, tr["x"][:, i], lw=1.2, label="actual")
        ax.set_ylabel(robot.operational_space.labels[i])
        _failure_line(ax, summary)
    axes[0].legend(loc="upper right", fontsize=8)
    pos = tr["e"][:, robot.operational_space.position_rows]
    axes[-1].plot(t, np.linalg.norm(pos, axis=1) * 1e3, lw=1)
    axes[-1].set_ylabel("‖e‖ [mm]")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{title}: operational-space tracking")
    written.append(save_figure(fig, out / "tracking.png"))

    fig, ax = new_figure(figsize=(8, 3.5))
    for j in range(robot.n):
        ax.plot(t, tr["q"][:, j], lw=1, label=f"q{j + 1}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad or m]")
    ax.legend(ncol=min(robot.n, 6), fontsize=7)
    ax.set_title(f"{title}: joint motion")
    _failure_line(ax, summary)
    written.append(save_figure(fig, out / "joints.png"))

    rows = (1 if robot.m else 0) + (1 if robot.p else 0)  # tensions, efforts (a robot may lack either)
    fig, axes = new_figure(rows, 1, figsize=(8, 3 * rows), sharex=True, squeeze=False)
    a_min, a_max = robot.actuation_bounds()
    axes[0, 0].set_title(f"{title}: actuation")
    if robot.m:
        ax = axes[0, 0]
        for i in range(robot.m):
            ax.plot(t, tr["a"][:, i], lw=1, label=robot.cable_names[i])
        for bound in (a_min[: robot.m].min(), a_max[: robot.m].max()):
            if np.isfinite(bound):
                ax.axhline(bound, color="gray", ls="--", lw=0.8)
        ax.set_ylabel("tension f [N]")
        ax.legend(ncol=min(robot.m, 8), fontsize=7)
    if robot.p:
        ax = axes[-1, 0]
        for k, j in enumerate(robot.actuated_coordinates):
            ax.plot(t, tr["a"][:, robot.m + k], lw=1, label=robot.coordinate_names[j])
        ax.set_ylabel("effort τ [N or N·m]")
        ax.legend(ncol=4, fontsize=7)
    axes[-1, 0].set_xlabel("t [s]")
    written.append(save_figure(fig, out / "actuation.png"))

    K = ControllerDiagnostics(tr["diagnostics"].T).manipulability
    if np.any(np.isfinite(K)):
        fig, ax = new_figure(figsize=(8, 3))
        ax.plot(t, K, lw=1.2)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("K(q)")
        ax.set_title(f"{title}: unilateral dexterity")
        _failure_line(ax, summary)
        written.append(save_figure(fig, out / "manipulability.png"))

    delta = ControllerDiagnostics(tr["diagnostics"].T).delta_min
    if scenario is not None and scenario.controller.interference.enabled and np.any(np.isfinite(delta)):
        cfg = scenario.controller.interference
        fig, ax = new_figure(figsize=(8, 3))
        ax.plot(t, delta, lw=1.2, label="δ_min")
        ax.axhline(cfg.buffer, color="gray", ls="--", lw=1, label=f"buffer {cfg.buffer:g} m")
        ax.axhline(cfg.hard_limit, color="k", lw=1, label=f"hard limit {cfg.hard_limit:g} m")
        ax.fill_between(t, cfg.hard_limit, cfg.buffer, color="r", alpha=0.08)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("δ_min [m]")
        ax.legend(fontsize=8)
        ax.set_title(f"{title}: closest cable-link distance")
        written.append(save_figure(fig, out / "interference.png"))
    return written
