"""`CableTables`: a robot's cable routing as frozen arrays, built once from the model.

Attachment points are numbered 0..N−1 in route order (cable after cable). A point is a world
point, a body point (in the body's frame, from its origin) or a pulley **slot**: the first
point of a route that starts at a base swivel pulley, which holds the pulley's leaving point A
at run time (it moves with the next point, B). Points on the same body form a **group**: one
body pose per group per evaluation. Consecutive points of one cable form a **segment**
(base end first).

Read by the compiled cable kernels (:mod:`drake_cable.model.cables`,
:mod:`drake_cable.kernels.cable_derivatives`), by :class:`~drake_cable.model.cables.CableRouting`
and by the cable force system. The arrays are read-only; :attr:`CableTables.kernel` holds
writable copies for the compiled kernels (numba dispatches read-only arrays more slowly).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from drake_cable.kernels.cables import BODY_POINT, PULLEY_POINT, WORLD_POINT  # point kinds, re-exported
from drake_cable.model.kinematic_tree import KinematicTree
from drake_cable.model.schema import WORLD, RobotSpec


def _frozen(values, dtype, shape=None) -> np.ndarray:
    array = np.array(values, dtype=dtype)
    if shape is not None:
        array = array.reshape(shape)
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class CableTables:
    """The cable routing of one robot (see the module docstring).

    Attributes:
        m: number of cables.
        point_kind: (N,) int64, WORLD_POINT, BODY_POINT or PULLEY_POINT.
        point_body: (N,) body name of each point (``"world"`` for world points and slots).
        point_group: (N,) int64, the group of each body point (−1 otherwise).
        point_local: (N, 3) body points in their body's frame [m] (0 elsewhere).
        point_fixed: (N, 3) world points [m] (0 elsewhere; slots hold their pulley's F).
        point_cable: (N,) int64, the cable of each point.
        group_bodies: (G,) names of the bodies carrying body points.
        group_joint: (G,) int64, the tree joint carrying each group's body.
        group_on_path: (G, n) bool, the joints whose motion moves each group's body.
        group_points: (G,) index arrays of each group's points.
        pulley_slot, pulley_next, pulley_cable: (K,) int64 per pulley: its slot, the next
            point (B) and its cable.
        pulley_F, pulley_axis: (K, 3) fixed entry point F (world) [m] and unit swivel axis.
        pulley_radius: (K,) [m].
        slot_next: (N,) int64, per point: the point after its pulley (−1 if not a slot).
        slot_F, slot_axis: (N, 3), slot_radius: (N,): per point, its pulley's F, axis, radius.
        segment_start, segment_end, segment_cable: (S,) int64 per segment: its two points
            (base end first) and its cable.
    """

    m: int
    point_kind: np.ndarray
    point_body: tuple[str, ...]
    point_group: np.ndarray
    point_local: np.ndarray
    point_fixed: np.ndarray
    point_cable: np.ndarray
    group_bodies: tuple[str, ...]
    group_joint: np.ndarray
    group_on_path: np.ndarray
    group_points: tuple[np.ndarray, ...]
    pulley_slot: np.ndarray
    pulley_next: np.ndarray
    pulley_cable: np.ndarray
    pulley_F: np.ndarray
    pulley_axis: np.ndarray
    pulley_radius: np.ndarray
    slot_next: np.ndarray
    slot_F: np.ndarray
    slot_axis: np.ndarray
    slot_radius: np.ndarray
    segment_start: np.ndarray
    segment_end: np.ndarray
    segment_cable: np.ndarray

    @property
    def n_points(self) -> int:
        return len(self.point_kind)

    @cached_property
    def path_joints(self) -> np.ndarray:
        """(·,) int64, ascending: the joints on some group's path, whose motion moves a body
        carrying attachments (∂L/∂q and the cable forces' kinematics need no others)."""
        return np.flatnonzero(np.asarray(self.group_on_path).any(axis=0)).astype(np.int64)

    @cached_property
    def kernel(self) -> CableTables:
        """The same tables with writable copies of the arrays, for the compiled kernels (numba
        dispatches read-only arrays more slowly). Never modify them."""
        if self.point_kind.flags.writeable:
            return self
        copies = {
            f.name: np.array(getattr(self, f.name))
            for f in dataclasses.fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }
        return dataclasses.replace(self, **copies)

    @cached_property
    def geometry_arguments(self) -> tuple:
        """The routing arguments of the compiled cable geometry, in its order (after the body
        poses): (point_group, point_local, point_fixed, pulley_slot, pulley_next, pulley_F,
        pulley_axis, pulley_radius, pulley_cable, segment_start, segment_end, segment_cable, m),
        the :attr:`kernel` copies."""
        k = self.kernel
        return (
            k.point_group,
            k.point_local,
            k.point_fixed,
            k.pulley_slot,
            k.pulley_next,
            k.pulley_F,
            k.pulley_axis,
            k.pulley_radius,
            k.pulley_cable,
            k.segment_start,
            k.segment_end,
            k.segment_cable,
            k.m,
        )


def build_cable_tables(spec: RobotSpec, tree: KinematicTree) -> CableTables:
    """The cable tables of a validated model on its kinematic tree."""
    kind, body, local, fixed, cable_of = [], [], [], [], []
    starts, ends, seg_cable = [], [], []
    slot, nxt, F, axis, radius, p_cable = [], [], [], [], [], []
    for c, cable in enumerate(spec.cables):
        first = len(kind)
        for a in cable.route:
            is_body = a.kind == "body"
            kind.append({"world": WORLD_POINT, "body": BODY_POINT, "pulley": PULLEY_POINT}[a.kind])
            body.append(a.body if is_body else WORLD)
            local.append(a.point if is_body else np.zeros(3))
            fixed.append(np.zeros(3) if is_body else a.point.copy())
            cable_of.append(c)
            if a.kind == "pulley":
                slot.append(len(kind) - 1)
                nxt.append(len(kind))
                F.append(a.point)
                axis.append(a.axis)
                radius.append(a.radius)
                p_cable.append(c)
        for i in range(first, len(kind) - 1):
            starts.append(i)
            ends.append(i + 1)
            seg_cable.append(c)
    N, n = len(kind), tree.n
    groups = list(dict.fromkeys(b for b in body if b != WORLD))
    slot_next = np.full(N, -1, dtype=np.int64)
    slot_F, slot_axis, slot_radius = np.zeros((N, 3)), np.zeros((N, 3)), np.zeros(N)
    for k, s in enumerate(slot):
        slot_next[s], slot_F[s], slot_axis[s], slot_radius[s] = nxt[k], F[k], axis[k], radius[k]
    ints = np.int64
    return CableTables(
        m=spec.m,
        point_kind=_frozen(kind, ints),
        point_body=tuple(body),
        point_group=_frozen([groups.index(b) if b != WORLD else -1 for b in body], ints),
        point_local=_frozen(local, float, (N, 3)),
        point_fixed=_frozen(fixed, float, (N, 3)),
        point_cable=_frozen(cable_of, ints),
        group_bodies=tuple(groups),
        group_joint=_frozen([tree.joint_of(g) for g in groups], ints),
        group_on_path=_frozen([tree.on_path(g) for g in groups], np.bool_, (len(groups), n)),
        group_points=tuple(_frozen([i for i, b in enumerate(body) if b == g], ints) for g in groups),
        pulley_slot=_frozen(slot, ints),
        pulley_next=_frozen(nxt, ints),
        pulley_cable=_frozen(p_cable, ints),
        pulley_F=_frozen(F, float, (len(slot), 3)),
        pulley_axis=_frozen(axis, float, (len(slot), 3)),
        pulley_radius=_frozen(radius, float),
        slot_next=_frozen(slot_next, ints),
        slot_F=_frozen(slot_F, float),
        slot_axis=_frozen(slot_axis, float),
        slot_radius=_frozen(slot_radius, float),
        segment_start=_frozen(starts, ints),
        segment_end=_frozen(ends, ints),
        segment_cable=_frozen(seg_cable, ints),
    )
