"""Colours shared by the PNG pictures and the HTML viewer (hex strings, sRGB).

Cables are coloured by cable (a categorical palette) in pictures of a model, and by tension
against their bounds in animations of a run (a three-stop scale: blue at f_min, green halfway,
red at f_max). The robot's own colours (links, joints, the operational frame's axes) are chosen
far (> 40 in 0-255 RGB distance) from every cable colour, so that a screenshot test can tell
them apart.
"""

from __future__ import annotations

import numpy as np

#: Categorical cable colours (matplotlib's tab10 without its grey, then lighter variants).
CABLE_PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#bcbd22",
    "#17becf",
    "#aec7e8",
    "#ffbb78",
    "#98df8a",
    "#ff9896",
    "#c5b0d5",
    "#c49c94",
    "#f7b6d2",
    "#dbdb8d",
    "#9edae5",
)

#: The robot's colours (one per kind of element).
ROBOT_COLORS = {
    "link": "#37474f",  # body segments (dark slate)
    "skeleton": "#90a4ae",  # parent origin → child joint point, for every body
    "joint": "#ffb300",  # joint points (amber) and joint axes
    "attachment": "#263238",  # outline of the cable attachment points on bodies
    "world_point": "#000000",  # fixed world attachment points and pulley entry points
    "pulley": "#546e7a",  # swivel pulley wheels
    "operational": "#d81b60",  # the operational point (magenta)
    "frame_x": "#ff0000",  # operational / world frame axes
    "frame_y": "#00c000",
    "frame_z": "#0000ff",
    "reference": "#000000",  # the reference path (dashed)
    "travelled": "#3949ab",  # the travelled path of the operational point
    "avoidance": "#ff6f00",  # travelled path and timeline where avoidance is active
    "failure": "#c62828",  # the failure moment
}

#: Tension colour scale: (fraction of the bound range, colour); 0 = f_min, 1 = f_max.
TENSION_STOPS = ((0.0, "#2166ac"), (0.5, "#1b9e77"), (1.0, "#b2182b"))


def cable_color(index: int) -> str:
    """The categorical colour of cable ``index`` (cycles after 18 cables)."""
    return CABLE_PALETTE[index % len(CABLE_PALETTE)]


def hex_to_rgb(color: str) -> np.ndarray:
    """'#rrggbb' → (3,) floats in [0, 1]."""
    h = color.lstrip("#")
    return np.array([int(h[i : i + 2], 16) for i in (0, 2, 4)], dtype=float) / 255.0


def tension_fraction(tensions: np.ndarray, f_min: np.ndarray, f_max: np.ndarray) -> np.ndarray:
    """(…, m) position of each tension [N] in its cable's range [f_min, f_max], clipped to [0, 1].

    Where f_max is infinite the largest tension of that cable in ``tensions`` takes its place
    (so an unbounded cable still spans the scale); an empty range maps to 0.5.
    """
    f = np.asarray(tensions, dtype=float)
    lo = np.asarray(f_min, dtype=float)
    hi = np.asarray(f_max, dtype=float).copy()
    if not np.all(np.isfinite(hi)):
        seen = np.nanmax(f.reshape(-1, f.shape[-1]), axis=0) if f.size else lo
        hi = np.where(np.isfinite(hi), hi, np.maximum(seen, lo))
    span = hi - lo
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(span > 0, (f - lo) / np.where(span > 0, span, 1.0), 0.5)
    return np.clip(np.nan_to_num(s, nan=0.0), 0.0, 1.0)


def tension_rgb(fraction) -> np.ndarray:
    """(…, 3) colours in [0, 1] of tension fractions (see ``TENSION_STOPS``, linear in RGB)."""
    s = np.asarray(fraction, dtype=float)
    xs = np.array([p for p, _ in TENSION_STOPS])
    cols = np.array([hex_to_rgb(c) for _, c in TENSION_STOPS])
    return np.stack([np.interp(s, xs, cols[:, k]) for k in range(3)], axis=-1)
