"""Drawing layers: the scene as styled primitives in world coordinates [m], one list for every
output format (the HTML viewer and the PNG renderer draw the same layers).

A :class:`Layer` has a ``kind``:

* ``lines``: ``xyz`` (F, n, 2, 3) segments;
* ``points``: ``xyz`` (F, n, 3);
* ``arcs``: wheels centre + R(cos φ u + sin φ w), φ ∈ [0, wrap] (``wrap`` absent: full circle),
  arrays ``centre``, ``u`` (F, n, 3), ``w`` (1, n, 3) (fixed swivel axes), ``wrap`` (F, n);
* ``path``: ``xyz`` (n, 3) vertices, drawn whole or, ``progressive``, up to the current frame,
  with ``flags`` (n,) marking vertices drawn in ``flag_color``.

F is 1 for fixed geometry. Colours: ``color`` for all items, or ``colors`` per item; with
``value`` (F, n) in [0, 1] a viewer may colour items on the tension scale instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_cable.visualization.palette import ROBOT_COLORS, cable_color
from drake_cable.visualization.run_frames import RunFrames
from drake_cable.visualization.scene import RobotLayout, SceneGeometry, scene_bounds

_C = ROBOT_COLORS
FRAME_COLORS = (_C["frame_x"], _C["frame_y"], _C["frame_z"])
#: Layers that the legend lists through the cable names (not as entries of their own).
CABLE_LAYERS = ("cables", "pulley_wraps", "attachments")


@dataclass
class Layer:
    """One kind of primitive with its style (see the module docstring). ``width`` and ``size``
    are in screen pixels at 100 % zoom; ``dash`` is a [on, off] pixel pattern."""

    id: str
    label: str
    kind: str
    arrays: dict[str, np.ndarray]
    color: str | None = None
    colors: list[str] | None = None
    width: float = 1.0
    size: float = 4.0
    shape: str = "circle"
    outline: str | None = None
    dash: list[float] | None = None
    progressive: bool = False
    flag_color: str | None = None
    radius: list[float] = field(default_factory=list)

    @property
    def n(self) -> int:
        """Number of items (segments, points, wheels or path vertices)."""
        key = "centre" if self.kind == "arcs" else "xyz"
        a = self.arrays[key]
        return a.shape[0] if self.kind == "path" else a.shape[1]

    @property
    def frames(self) -> int:
        """1 (fixed) or F."""
        if self.kind == "path":
            return 1
        return self.arrays["centre" if self.kind == "arcs" else "xyz"].shape[0]

    def item_colors(self) -> list[str]:
        """One colour per item (categorical)."""
        if self.colors is not None:
            return [self.colors[i % len(self.colors)] for i in range(self.n)]
        return [self.color or "#000000"] * self.n


def _lines(id_, label, xyz, color=None, width=2.0, **style) -> Layer:
    return Layer(
        id_, label, "lines", {"xyz": np.asarray(xyz, dtype=float)}, color=color, width=width, **style
    )


def _points(id_, label, xyz, color=None, size=4.0, **style) -> Layer:
    return Layer(id_, label, "points", {"xyz": np.asarray(xyz, dtype=float)}, color=color, size=size, **style)


def marker_length(layout: RobotLayout, geometry: SceneGeometry) -> float:
    """A length for markers (frames, joint axes): 8 % of the scene's diagonal, ≥ 2 cm [m]."""
    lo, hi = scene_bounds(layout, geometry)
    return max(0.08 * float(np.linalg.norm(hi - lo)), 0.02)


def robot_layers(layout: RobotLayout, geometry: SceneGeometry, tension_fraction=None) -> list[Layer]:
    """The robot's layers, back to front in draw order: skeleton, links, joint axes, joints,
    cables, pulley wheels and the cable on them, attachment points (on bodies and in the world),
    the operational point and frame, the world frame. ``tension_fraction`` (F, m) adds the
    per-frame tension values to the cable layers."""
    g = geometry
    size = marker_length(layout, g)
    rev = layout.coordinate_revolute
    hinge = np.stack([g.joint_points, g.joint_points + 0.6 * size * g.joint_axes], axis=2)[:, rev]
    origin = g.body_origins[:, layout.coordinate_body[~rev]]  # a slide is drawn where it moved to
    slide = np.stack([origin, origin + 0.6 * size * g.joint_axes[:, ~rev]], axis=2)
    tips = g.op_point[:, None] + size * g.op_rotation.transpose(0, 2, 1)  # rows: body x, y, z
    triad = np.stack([np.repeat(g.op_point[:, None], 3, axis=1), tips], axis=2)
    world = np.stack([np.zeros((3, 3)), size * np.eye(3)], axis=1)[None]
    cables = _lines(
        "cables", "cables", g.cable_segments, width=3, colors=[cable_color(c) for c in layout.segment_cable]
    )
    if tension_fraction is not None:
        cables.arrays["value"] = tension_fraction[:, layout.segment_cable]
    layers = [
        _lines("skeleton", "body frames → joints", g.skeleton, _C["skeleton"], 3),
        _lines("links", "links (segments)", g.link_segments, _C["link"], 7),
        _lines("joint_axes", "revolute joint axes", hinge, _C["joint"], 2),
        _lines("joint_slides", "prismatic joint axes", slide, _C["joint"], 2, dash=[4, 3]),
        _points("joints", "revolute joints", g.joint_points[:, rev], _C["joint"], 5, outline=_C["link"]),
        cables,
    ]
    if layout.pulleys:
        pulley_cables = [p.cable for p in layout.pulleys]
        arrays = {"centre": g.pulley_centre, "u": g.pulley_u, "w": g.pulley_w[:1]}
        radius = [p.radius for p in layout.pulleys]
        wheel = Layer("pulley_wheels", "swivel pulleys", "arcs", arrays, color=_C["pulley"], width=1.5)
        wheel.radius = radius
        wrap = Layer("pulley_wraps", "cable on pulley", "arcs", dict(arrays, wrap=g.pulley_wrap), width=3)
        wrap.colors, wrap.radius = [cable_color(c) for c in pulley_cables], radius
        if tension_fraction is not None:
            wrap.arrays["value"] = tension_fraction[:, pulley_cables]
        layers += [wheel, wrap]
    layers += [
        _points(
            "attachments",
            "cable attachments on bodies",
            g.attachments,
            size=3.5,
            colors=[cable_color(c) for c in layout.attachment_cable],
            outline=_C["attachment"],
        ),
        _points(
            "world_points",
            "world attachment points",
            layout.world_points[None],
            _C["world_point"],
            4,
            shape="square",
        ),
        _points(
            "op_point", "operational point", g.op_point[:, None], _C["operational"], 6, outline="#ffffff"
        ),
        _lines("op_frame", "operational body frame", triad, width=2.5, colors=list(FRAME_COLORS)),
        _lines("world_frame", "world frame", world, width=2, colors=list(FRAME_COLORS)),
    ]
    return layers


def run_path_layers(frames: RunFrames) -> list[Layer]:
    """The reference path (dashed) and the travelled path of the operational point (drawn up to
    the current frame, in the avoidance colour where avoidance is active)."""
    reference = Layer(
        "reference", "reference path", "path", {"xyz": frames.reference_path}, color=_C["reference"]
    )
    reference.width, reference.dash = 1.5, [6, 4]
    travelled = Layer(
        "travelled",
        "travelled path (orange: avoidance active)" if frames.avoidance_active.any() else "travelled path",
        "path",
        {"xyz": frames.travelled_path, "flags": frames.avoidance_active.astype(float)},
        color=_C["travelled"],
        width=2,
        progressive=True,
        flag_color=_C["avoidance"],
    )
    return [reference, travelled]


def layer_polylines(layer: Layer, frame: int) -> list[np.ndarray]:
    """The layer's items at ``frame`` as world polylines (k, 3) [m] (lines and arcs; a path is
    one polyline up to ``frame`` if progressive). Items with non-finite points are dropped."""
    f = 0 if layer.frames == 1 else frame
    a = layer.arrays
    if layer.kind == "lines":
        out = list(a["xyz"][f])
    elif layer.kind == "arcs":
        out = []
        for i in range(layer.n):
            end = a["wrap"][f, i] if "wrap" in a else 2.0 * np.pi
            phi = np.linspace(0.0, end, max(4, int(np.ceil(end / (2 * np.pi) * 48))) + 1)[:, None]
            c, u, w = a["centre"][f, i], a["u"][f, i], a["w"][0, i]
            out.append(c + layer.radius[i] * (np.cos(phi) * u + np.sin(phi) * w))
    elif layer.kind == "path":
        pts = a["xyz"][: frame + 1] if layer.progressive else a["xyz"]
        out = [pts] if len(pts) > 1 else []
    else:
        return []
    return [p for p in out if np.all(np.isfinite(p))]


def legend_entries(layers: list[Layer]) -> list[dict]:
    """Legend rows {id, label, color, symbol} of the non-empty, non-cable layers; ``symbol`` is
    line | dash | dot | square | ring | triad."""
    out = []
    for layer in layers:
        if layer.id in CABLE_LAYERS or not layer.n:
            continue
        symbol = {"lines": "line", "points": "dot", "arcs": "ring", "path": "line"}[layer.kind]
        if layer.shape == "square":
            symbol = "square"
        if layer.dash:
            symbol = "dash"
        if layer.id in ("op_frame", "world_frame"):
            symbol = "triad"
        out.append({"id": layer.id, "label": layer.label, "color": layer.item_colors()[0], "symbol": symbol})
    return out
