"""The scene of a robot: what to draw, as world-frame geometry, from the public model API only.

:class:`RobotLayout` holds what does not change with q (names, the body tree, fixed world
points, swivel pulleys, tension bounds); :func:`robot_geometry` evaluates the moving geometry at
one or many joint positions into a :class:`SceneGeometry` whose arrays have a leading frame axis
(F = 1 for a picture). No output format lives here: the PNG renderer
(:mod:`~drake_cable.visualization.picture`) and the HTML writer
(:mod:`~drake_cable.visualization.html`) both draw a ``SceneGeometry``.

Units m and rad, world frame (z up). Cable attachment j of a cable sits at the base end of its
j-th segment (j = 0) or at the distal end of segment j − 1 (models/README.md: consecutive
route points form straight segments, base end first; a swivel pulley's slot is the leaving
point A).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Pulley:
    """A base swivel pulley: entry point F (world) [m], unit swivel axis v, radius R [m]."""

    cable: int
    point: np.ndarray
    axis: np.ndarray
    radius: float


@dataclass(frozen=True)
class RobotLayout:
    """What a robot's scene keeps at every q.

    Attributes:
        name, description: the model's.
        cable_names: (m,) in model order. segment_cable: (S,) cable of each cable segment.
        link_names: bodies that carry a ``segment`` (``robot.link_segment_bodies``).
        body_names: every body, model order. body_parent: (b,) index of the parent body, −1
            for the world. body_last_coordinate: (b,) the coordinate whose child frame is the
            body's frame (the last DoF of its joint); body_first_coordinate: (b,) the first DoF
            of its joint (next to the parent).
        coordinate_revolute: (n,) True for rotational DoFs, False for translations.
        coordinate_body: (n,) the body each coordinate belongs to.
        pulleys: the swivel pulleys. world_points: (W, 3) fixed world attachment points [m].
        attachment_cable: (P,) cable of each attachment point on a body;
            attachment_segment, attachment_end: (P,) where it sits in ``cable_segments``.
        tension_min, tension_max: (m,) tension bounds [N] (``actuation_bounds``).
        operational_type ("position" | "pose"), operational_axes, operational_body,
        operational_offset (3,) [m, body frame].
    """

    name: str
    description: str
    cable_names: tuple[str, ...]
    segment_cable: np.ndarray
    link_names: tuple[str, ...]
    body_names: tuple[str, ...]
    body_parent: np.ndarray
    body_last_coordinate: np.ndarray
    body_first_coordinate: np.ndarray
    coordinate_revolute: np.ndarray
    coordinate_body: np.ndarray
    pulleys: tuple[Pulley, ...]
    world_points: np.ndarray
    attachment_cable: np.ndarray
    attachment_segment: np.ndarray
    attachment_end: np.ndarray
    tension_min: np.ndarray
    tension_max: np.ndarray
    operational_type: str
    operational_axes: str
    operational_body: str
    operational_offset: np.ndarray

    @property
    def m(self) -> int:
        return len(self.cable_names)


@dataclass
class SceneGeometry:
    """The moving geometry at F joint positions, world frame [m].

    Attributes:
        q: (F, n) joint positions, model order.
        cable_segments: (F, S, 2, 3) base end first. link_segments: (F, k, 2, 3).
        skeleton: (F, b', 2, 3) for every body with a parent body: the parent's origin → the
            body's joint point (the rigid part of the parent that carries the joint).
        body_origins: (F, b, 3). joint_points, joint_axes: (F, n, 3) (axes unit).
        attachments: (F, P, 3) cable attachment points on bodies.
        pulley_centre, pulley_u, pulley_w: (F, k, 3) wheel centre and the unit in-plane basis
            (u from the centre towards F, w = v); the wheel is centre + R(cos φ u + sin φ w).
        pulley_wrap: (F, k) wrapped angle θ_A [rad]: the cable lies on φ ∈ [0, θ_A].
        op_point: (F, 3). op_rotation: (F, 3, 3) the operational body's world orientation.
    """

    q: np.ndarray
    cable_segments: np.ndarray
    link_segments: np.ndarray
    skeleton: np.ndarray
    body_origins: np.ndarray
    joint_points: np.ndarray
    joint_axes: np.ndarray
    attachments: np.ndarray
    pulley_centre: np.ndarray
    pulley_u: np.ndarray
    pulley_w: np.ndarray
    pulley_wrap: np.ndarray
    op_point: np.ndarray
    op_rotation: np.ndarray

    @property
    def frames(self) -> int:
        return self.q.shape[0]

    def frame(self, k: int) -> SceneGeometry:
        """Frame k alone (F = 1)."""
        return SceneGeometry(**{name: value[k : k + 1] for name, value in vars(self).items()})


def robot_layout(robot) -> RobotLayout:
    """The static part of ``robot``'s scene (a :class:`~drake_cable.CableRobot`)."""
    spec = robot.spec
    names = tuple(b.name for b in spec.bodies)
    index = {name: i for i, name in enumerate(names)}
    parent = np.array([index.get(b.joint.parent, -1) for b in spec.bodies], dtype=int)
    tree = robot.kinematic_tree
    if tuple(tree.body_names) != names:
        raise ValueError(
            f"{robot.name}: the kinematic tree's bodies {tree.body_names} differ from the model's {names}"
        )
    last = tree.body_joint  # the joint whose child frame is the body's frame
    revolute = tree.revolute
    owner = tree.coordinate_body
    pulleys, world, att_cable, att_seg, att_end = [], [], [], [], []
    seg = 0
    for c, cable in enumerate(spec.cables):
        for j, a in enumerate(cable.route):
            if a.kind == "pulley":
                axis = np.asarray(a.axis, dtype=float)
                pulleys.append(Pulley(c, np.asarray(a.point, float), axis / np.linalg.norm(axis), a.radius))
                world.append(a.point)
            elif a.kind == "world":
                world.append(a.point)
            elif a.kind == "body":
                att_cable.append(c)
                att_seg.append(seg if j == 0 else seg + j - 1)
                att_end.append(0 if j == 0 else 1)
        seg += len(cable.route) - 1
    segment_cable = np.asarray(robot.tick_terms(robot.q_initial, np.zeros(robot.n)).segment_cable, dtype=int)
    if len(segment_cable) != seg:
        raise ValueError(f"{robot.name}: {len(segment_cable)} cable segments, the routes give {seg}")
    a_min, a_max = robot.actuation_bounds()
    op = spec.operational_space
    return RobotLayout(
        name=robot.name,
        description=spec.description,
        cable_names=tuple(robot.cable_names),
        segment_cable=segment_cable,
        link_names=tuple(robot.link_segment_bodies),
        body_names=names,
        body_parent=parent,
        body_last_coordinate=np.array(last, dtype=int),
        body_first_coordinate=np.array(
            [
                int(np.flatnonzero((tree.coordinate_body == b) & (tree.stack == 0))[0])
                for b in range(len(names))
            ],
            dtype=int,
        ),
        coordinate_revolute=np.array(revolute, dtype=bool),
        coordinate_body=np.array(owner, dtype=int),
        pulleys=tuple(pulleys),
        world_points=np.array(world, dtype=float).reshape(-1, 3),
        attachment_cable=np.array(att_cable, dtype=int),
        attachment_segment=np.array(att_seg, dtype=int),
        attachment_end=np.array(att_end, dtype=int),
        tension_min=a_min[: robot.m],
        tension_max=a_max[: robot.m],
        operational_type=op.type,
        operational_axes=op.axes,
        operational_body=op.body,
        operational_offset=np.asarray(op.offset, dtype=float).reshape(3),
    )


def robot_geometry(robot, layout: RobotLayout, Q) -> SceneGeometry:
    """The scene geometry at each row of Q (F, n) (or at one q (n,)), model order.

    Cable and link segments and joint points come from ``robot.tick_terms``; body frames from
    ``robot.joint_kinematics``; the swivel pulley wheels from their entry point, axis, radius
    and the leaving point A (cables.py: C = F + R e, e the unit part of B − F normal to v).
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    F, n = Q.shape
    if n != robot.n:
        raise ValueError(f"{robot.name}: q must have {robot.n} entries (model order), got {n}")
    zero = np.zeros(n)
    cab, link, points, axes, origins, rotations = [], [], [], [], [], []
    last = layout.body_last_coordinate
    for q in Q:
        t = robot.tick_terms(q, zero)
        cab.append(t.cable_segments)
        link.append(t.link_segments)
        points.append(t.joint_points)
        axes.append(t.joint_axes)
        R, p, _, _ = robot.joint_kinematics(q)
        origins.append(p[last])
        rotations.append(R[last])
    cable_segments = np.array(cab).reshape(F, -1, 2, 3)
    joint_points = np.array(points).reshape(F, n, 3)
    body_origins = np.array(origins).reshape(F, -1, 3)
    body_rot = np.array(rotations).reshape(F, -1, 3, 3)
    has_parent = np.flatnonzero(layout.body_parent >= 0)
    first = layout.body_first_coordinate
    skeleton = np.stack(
        [body_origins[:, layout.body_parent[has_parent]], joint_points[:, first[has_parent]]], axis=2
    )
    op = layout.body_names.index(layout.operational_body)
    op_rotation = body_rot[:, op]
    op_point = np.einsum("fij,j->fi", op_rotation, layout.operational_offset) + body_origins[:, op]
    attachments = cable_segments[:, layout.attachment_segment, layout.attachment_end]
    centre, u, w, wrap = _pulley_wheels(layout, cable_segments)
    return SceneGeometry(
        q=Q.copy(),
        cable_segments=cable_segments,
        link_segments=np.array(link).reshape(F, -1, 2, 3),
        skeleton=skeleton.reshape(F, -1, 2, 3),
        body_origins=body_origins,
        joint_points=joint_points,
        joint_axes=np.array(axes).reshape(F, n, 3),
        attachments=attachments.reshape(F, -1, 3),
        pulley_centre=centre,
        pulley_u=u,
        pulley_w=w,
        pulley_wrap=wrap,
        op_point=op_point,
        op_rotation=op_rotation,
    )


def _first_segment(layout: RobotLayout, cable: int) -> int:
    return int(np.flatnonzero(layout.segment_cable == cable)[0])


def _pulley_wheels(layout: RobotLayout, cable_segments: np.ndarray):
    """(centre, u, w, wrap) of every swivel pulley in every frame (see SceneGeometry)."""
    F = cable_segments.shape[0]
    k = len(layout.pulleys)
    centre, u, w = (np.zeros((F, k, 3)) for _ in range(3))
    wrap = np.zeros((F, k))
    for i, pulley in enumerate(layout.pulleys):
        first = _first_segment(layout, pulley.cable)
        A = cable_segments[:, first, 0]
        B = cable_segments[:, first, 1]
        v = pulley.axis
        d = B - pulley.point
        d_perp = d - (d @ v)[:, None] * v
        norm = np.linalg.norm(d_perp, axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            e = d_perp / norm
        c = pulley.point + pulley.radius * e
        rel = A - c
        wrap[:, i] = np.mod(np.arctan2(rel @ v, np.einsum("fj,fj->f", rel, -e)), 2.0 * np.pi)
        centre[:, i], u[:, i], w[:, i] = c, -e, v
    return centre, u, w, wrap


def scene_bounds(layout: RobotLayout, geometry: SceneGeometry) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) (3,) corners of the box holding every drawn point in every frame [m]."""
    parts = [
        geometry.cable_segments.reshape(-1, 3),
        geometry.link_segments.reshape(-1, 3),
        geometry.body_origins.reshape(-1, 3),
        geometry.joint_points.reshape(-1, 3),
        geometry.op_point.reshape(-1, 3),
        layout.world_points,
    ]
    pts = np.concatenate(parts)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not len(pts):
        return -np.ones(3), np.ones(3)
    return pts.min(axis=0), pts.max(axis=0)
