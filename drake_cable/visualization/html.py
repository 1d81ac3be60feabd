"""Self-contained HTML scenes: a robot at a pose, or a run played back with a time slider.

A scene is a JSON **document** of drawing primitives in world coordinates [m] (lines, points,
wheel arcs, paths; per-frame arrays as base64 little-endian float32), built here from a
:class:`~drake_cable.visualization.scene.SceneGeometry`; the page's small canvas renderer
(``viewer.js``, in this package) projects and draws them. One file holds the page, the
renderer and the data: it opens from disk with no server, and its Content-Security-Policy
forbids every network request (``default-src 'none'``).

Document layout (``version`` 1): ``title``, ``subtitle``, ``bounds`` [[low], [high]],
``frames`` F, ``times`` (F,), ``layers`` (each: ``id``, ``label``, ``kind`` in lines | points |
arcs | path, ``n`` items, ``frames`` 1 or F, the arrays and styles), ``legend`` entries,
``cables`` (name and colour per cable), ``tension`` (colour stops and bounds, runs only),
``timeline`` (duration, failure, avoidance intervals) and ``readouts``.
"""

from __future__ import annotations

import base64
import json
import re
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np

from drake_cable.output_set import step
from drake_cable.visualization.layers import Layer, legend_entries, robot_layers, run_path_layers
from drake_cable.visualization.palette import ROBOT_COLORS, TENSION_STOPS, cable_color
from drake_cable.visualization.run_frames import RunFrames
from drake_cable.visualization.scene import RobotLayout, SceneGeometry, scene_bounds

DOCUMENT_VERSION = 1


def encode(values) -> str:
    """An array as base64 of little-endian float32 (row-major), the viewer's array format."""
    return base64.b64encode(np.ascontiguousarray(values, dtype="<f4").tobytes()).decode("ascii")


def decode(text: str, shape=None) -> np.ndarray:
    """Inverse of :func:`encode` (float32 → float64), reshaped to ``shape`` if given."""
    a = np.frombuffer(base64.b64decode(text), dtype="<f4").astype(float)
    return a.reshape(shape) if shape is not None else a


def layer_json(layer: Layer) -> dict:
    """A layer as the viewer reads it (arrays encoded, styles as given)."""
    out = {"id": layer.id, "label": layer.label, "kind": layer.kind, "n": layer.n, "frames": layer.frames}
    out.update({key: encode(value) for key, value in layer.arrays.items()})
    style = {
        "color": layer.color,
        "colors": layer.colors,
        "width": layer.width,
        "size": layer.size,
        "shape": layer.shape,
        "outline": layer.outline,
        "dash": layer.dash,
        "progressive": layer.progressive or None,
        "flag_color": layer.flag_color,
        "radius": layer.radius or None,
    }
    out.update({key: value for key, value in style.items() if value is not None})
    return out


def _document(layout: RobotLayout, geometry: SceneGeometry, layers, title, subtitle, times) -> dict:
    lo, hi = scene_bounds(layout, geometry)
    return {
        "version": DOCUMENT_VERSION,
        "title": title,
        "subtitle": subtitle,
        "bounds": [lo.tolist(), hi.tolist()],
        "frames": geometry.frames,
        "times": encode(times),
        "layers": [layer_json(layer) for layer in layers],
        "legend": legend_entries(layers),
        "cables": [{"name": n, "color": cable_color(i)} for i, n in enumerate(layout.cable_names)],
        "tension": None,
        "timeline": None,
        "readouts": [],
    }


def robot_document(layout: RobotLayout, geometry: SceneGeometry, *, title=None, subtitle="") -> dict:
    """The document of a robot at one pose (geometry frame 0)."""
    g = geometry.frame(0)
    title = title or f"{layout.name}"
    return _document(layout, g, robot_layers(layout, g), title, subtitle, np.zeros(1))


def run_document(layout: RobotLayout, frames: RunFrames, *, title: str, subtitle: str = "") -> dict:
    """The document of a run: the robot per frame with cables coloured by tension, the
    reference path (dashed) and the travelled path (orange where avoidance is active), the
    failure and avoidance moments on the timeline, and per-frame readouts."""
    g = frames.geometry
    layers = run_path_layers(frames) + robot_layers(layout, g, frames.tension_fraction)
    doc = _document(layout, g, layers, title, subtitle, frames.t)
    doc["tension"] = {
        "stops": [list(s) for s in TENSION_STOPS],
        "min": layout.tension_min.tolist(),
        "max": [x if np.isfinite(x) else None for x in layout.tension_max.tolist()],
    }
    failure = None
    if not frames.success:
        failure = {"t": frames.failure_time, "reason": frames.failure_reason or "failure"}
    doc["timeline"] = {
        "duration": frames.planned_duration,
        "traced": frames.duration,
        "failure": failure,
        "avoidance": [list(iv) for iv in frames.avoidance_intervals],
        "avoidance_color": ROBOT_COLORS["avoidance"],
        "failure_color": ROBOT_COLORS["failure"],
    }
    doc["readouts"] = [
        {"id": key, "label": label, "unit": unit, "values": encode(values)}
        for key, (label, unit, values) in frames.readouts.items()
    ]
    return doc


@cache
def _asset(name: str) -> str:
    return resources.files("drake_cable.visualization").joinpath(name).read_text(encoding="utf-8")


def _escape_script(text: str) -> str:
    """JavaScript source safe inside a <script> element (no closing tag, no comment opener)."""
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def document_html(document: dict) -> str:
    """The self-contained page of a document."""
    # "<" only occurs inside JSON strings, where \u003c is the same character: the data can
    # neither end its <script> element nor open anything.
    data = json.dumps(document, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")
    title = str(document.get("title", "scene")).replace("&", "&amp;").replace("<", "&lt;")
    title = title.encode("ascii", "xmlcharrefreplace").decode("ascii")  # the page stays ASCII
    parts = {
        "TITLE": title,
        "CSS": _asset("viewer.css"),
        "DATA": data,
        "JS": _escape_script(_asset("viewer.js")),
    }
    return re.sub(r"\{\{(TITLE|CSS|DATA|JS)\}\}", lambda m: parts[m.group(1)], _asset("viewer.html"))


def write_html(document: dict, path: str | Path) -> Path:
    """Write a document's page to ``path`` (UTF-8); returns the path."""
    path = Path(path)
    step(f"write {path.name}")
    path.write_text(document_html(document), encoding="utf-8")
    return path
