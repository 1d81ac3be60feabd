"""PNG pictures of a scene's layers (matplotlib on the Agg canvas, no pyplot state, no display):
a perspective view beside three orthographic ones (top xy, front xz, side yz), a legend with
every cable's colour, and the model's name.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection

from drake_cable.visualization.layers import (
    CABLE_LAYERS,
    Layer,
    layer_polylines,
    legend_entries,
    robot_layers,
)
from drake_cable.visualization.palette import cable_color, tension_rgb
from drake_cable.visualization.scene import RobotLayout, SceneGeometry, scene_bounds

#: Perspective view direction [deg], as the HTML viewer's "iso" view.
ELEVATION, AZIMUTH = 22.0, -60.0
_PT = 0.62  # points per viewer pixel
_ORTHO = (("top (x, y)", (0, 1)), ("front (x, z)", (0, 2)), ("side (y, z)", (1, 2)))
_FRAME_AXES = ("x", "y", "z")


def _item_colors(layer: Layer, frame: int, color_by: str) -> list:
    if color_by == "tension" and "value" in layer.arrays:
        values = layer.arrays["value"][min(frame, layer.arrays["value"].shape[0] - 1)]
        return [tuple(c) for c in tension_rgb(values)]
    return layer.item_colors()


def _draw(ax, layer: Layer, frame: int, color_by: str, axes3d: bool, dims=(0, 1)) -> None:
    colors = _item_colors(layer, frame, color_by)
    style = {"linestyles": (0, tuple(d * 0.6 for d in layer.dash)) if layer.dash else "solid"}
    if layer.kind == "points":
        f = 0 if layer.frames == 1 else frame
        pts = layer.arrays["xyz"][f]
        keep = np.all(np.isfinite(pts), axis=1)
        if not keep.any():
            return
        marker = "s" if layer.shape == "square" else "o"
        kw = dict(
            s=(layer.size * 1.3) ** 2, marker=marker, edgecolors=layer.outline or "none", linewidths=0.6
        )
        cols = [c for c, k in zip(colors, keep) if k]
        if axes3d:
            ax.scatter(*pts[keep].T, c=cols, depthshade=False, zorder=5, **kw)
        else:
            ax.scatter(pts[keep, dims[0]], pts[keep, dims[1]], c=cols, zorder=5, **kw)
        return
    lines = layer_polylines(layer, frame)
    if not lines:
        return
    if layer.kind == "path" and "flags" in layer.arrays and layer.progressive:  # split where flagged
        pts = lines[0]
        flags = layer.arrays["flags"][1 : len(pts)] > 0.5
        lines = [pts[i : i + 2] for i in range(len(pts) - 1)]
        colors = [layer.flag_color if f else layer.color for f in flags]
    elif len(colors) != len(lines):
        colors = [colors[0]] * len(lines)
    width = layer.width * _PT
    if axes3d:
        ax.add_collection3d(
            Line3DCollection(lines, colors=colors, linewidths=width, capstyle="round", **style)
        )
    else:
        ax.add_collection(
            LineCollection(
                [p[:, dims] for p in lines], colors=colors, linewidths=width, capstyle="round", **style
            )
        )


def _box(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A box around (lo, hi) with no side shorter than 15 % of the longest, plus a 5 % margin."""
    span = hi - lo
    side = np.maximum(span, 0.15 * max(span.max(), 0.1))
    mid = 0.5 * (lo + hi)
    half = 0.5 * side * 1.1
    return mid - half, mid + half


def render_layers_png(
    layers: list[Layer],
    bounds: tuple[np.ndarray, np.ndarray],
    path: str | Path,
    *,
    title: str,
    subtitle: str = "",
    cables: list[tuple[str, str]] = (),
    frame: int = 0,
    color_by: str = "cable",
    dpi: int = 110,
) -> Path:
    """Draw ``layers`` at ``frame`` into a PNG: perspective + top/front/side views, legend.

    Args:
        bounds: (low, high) corners of the scene [m]. cables: (name, colour) legend rows.
        color_by: "cable" (categorical) or "tension" (the layers' ``value`` arrays).
    """
    fig = Figure(figsize=(13, 7.4))  # no pyplot: the caller's backend and state are left alone
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(
        3, 3, width_ratios=(1.0, 1.0, 0.9), left=0.01, right=0.99, top=0.9, bottom=0.16, hspace=0.35
    )
    lo, hi = _box(*bounds)
    ax = fig.add_subplot(grid[:, :2], projection="3d", proj_type="persp", focal_length=1.6)
    for layer in layers:
        _draw(ax, layer, frame, color_by, True)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo, zoom=1.1)
    ax.view_init(elev=ELEVATION, azim=AZIMUTH)
    for name, axis in zip(_FRAME_AXES, (ax.xaxis, ax.yaxis, ax.zaxis)):
        axis.set_major_locator(MaxNLocator(5))
        axis.set_label_text(f"{name} [m]", fontsize=8)
        axis.set_tick_params(labelsize=7)
    for k, (label, dims) in enumerate(_ORTHO):
        a2 = fig.add_subplot(grid[k, 2])
        for layer in layers:
            _draw(a2, layer, frame, color_by, False, dims)
        a2.set_xlim(lo[dims[0]], hi[dims[0]])
        a2.set_ylim(lo[dims[1]], hi[dims[1]])
        a2.set_aspect("equal", adjustable="box")
        a2.set_title(label, fontsize=9)
        a2.tick_params(labelsize=7)
        a2.grid(True, lw=0.3, alpha=0.5)
    handles = [Line2D([], [], color=c, lw=2.2, label=name) for name, c in cables]
    for entry in legend_entries(layers):
        style = {"line": {"lw": 2}, "dash": {"lw": 1.6, "ls": "--"}, "triad": {"lw": 2}}.get(entry["symbol"])
        if style is None:
            marker = {"dot": "o", "square": "s", "ring": "o"}[entry["symbol"]]
            face = "none" if entry["symbol"] == "ring" else entry["color"]
            style = {
                "ls": "none",
                "marker": marker,
                "markerfacecolor": face,
                "markeredgecolor": entry["color"],
            }
        label = entry["label"] + (" (x red, y green, z blue)" if entry["symbol"] == "triad" else "")
        handles.append(Line2D([], [], color=entry["color"], label=label, **style))
    fig.legend(
        handles=handles, loc="lower center", ncol=min(6, max(1, len(handles))), fontsize=8, frameon=False
    )
    fig.suptitle(title, fontsize=13, x=0.01, ha="left", y=0.985)
    if subtitle:
        fig.text(0.01, 0.935, subtitle, fontsize=9, color="#455a64")
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    return path


def render_robot_png(
    layout: RobotLayout, geometry: SceneGeometry, path: str | Path, *, subtitle: str = "", dpi: int = 110
) -> Path:
    """The picture of a robot at geometry frame 0, cables coloured by cable."""
    g = geometry.frame(0)
    layers = robot_layers(layout, g)
    about = " ".join(layout.description.split())
    title = layout.name + (f": {textwrap.shorten(about, 120, placeholder=' …')}" if about else "")
    cables = [(name, cable_color(i)) for i, name in enumerate(layout.cable_names)]
    legend_cables = cables if any(layer.id in CABLE_LAYERS and layer.n for layer in layers) else []
    return render_layers_png(
        layers, scene_bounds(layout, g), path, title=title, subtitle=subtitle, cables=legend_cables, dpi=dpi
    )
