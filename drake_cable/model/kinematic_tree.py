"""`KinematicTree`: a robot's joint tree as frozen arrays, one entry per single-DoF joint.

Every joint of a model is a stack of single-DoF revolute/prismatic joints
(:mod:`drake_cable.model.joint_types`), so the tree has exactly one single-DoF joint per
coordinate and joint k *is* coordinate k (model order). Joint k connects the body carried by
joint ``parent[k]`` (−1: the world) to its child body:

* its **joint frame** F sits in the parent body frame P at ``location[k]`` [m] with the fixed
  orientation ``rotation[k]`` = R_PF (the model's joint ``location``/``rotation`` on the first
  joint of a stack; the identity, at the origin, inside a stack);
* ``axis[k]`` is a unit vector in F; the child body frame is F turned by Rot(axis, q_k)
  (revolute) or shifted by axis·q_k (prismatic).

So with R_P, p_P the parent's world pose, R_F = R_P·R_PF, the world axis a_k = R_F·axis_k,
the joint point o_k = p_P + R_P·location_k, and the child's pose is (Rot_W(a_k, q_k)·R_F, o_k)
or (R_F, o_k + a_k q_k). ``rotated[k]`` is False when R_PF is the identity: the compiled
kernels (:mod:`drake_cable.kernels.kinematics`) then skip the product, so their arithmetic for
unrotated frames is unchanged.

Built once per robot (:func:`build_kinematic_tree`), read by the compiled kernels, by
:class:`~drake_cable.model.cable_tables.CableTables`, by the plant builder and by the cable
force system. The arrays are read-only; :attr:`KinematicTree.kernel` holds writable copies for
the compiled kernels (numba dispatches read-only arrays more slowly).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from drake_cable.model.joint_types import JOINT_TYPES
from drake_cable.model.schema import WORLD, RobotSpec

_UNIT = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class KinematicTree:
    """The joint tree of one robot (see the module docstring), model order throughout.

    Attributes:
        n: number of single-DoF joints (= coordinates).
        parent: (n,) int64, the joint carrying each joint's parent body (−1: the world).
        rotation: (n, 3, 3) R_PF, the joint frame's fixed orientation in the parent body frame.
        rotated: (n,) bool, ``rotation[k]`` is not the identity.
        location: (n, 3) joint-frame origin in the parent body frame [m].
        axis: (n, 3) unit joint axis in the joint frame.
        revolute: (n,) bool, True for revolute, False for prismatic joints.
        order: (n,) int64, the joints parents-first.
        ancestor_or_self: (n, n) bool, [j, k] is True if joint j is joint k or one of its
            ancestors (j lies on the path from k's child body to the world).
        body_names: the moving bodies, model order.
        body_joint: (len(body_names),) int64, the joint carrying each body (the last joint of
            its stack: its child is the body itself, the others' are massless).
        coordinate_body: (n,) int64, index into ``body_names`` of the body whose joint owns
            each coordinate.
        stack: (n,) int64, each joint's position in its body's stack (0: next to the parent).
    """

    n: int
    parent: np.ndarray
    rotation: np.ndarray
    rotated: np.ndarray
    location: np.ndarray
    axis: np.ndarray
    revolute: np.ndarray
    order: np.ndarray
    ancestor_or_self: np.ndarray
    body_names: tuple[str, ...]
    body_joint: np.ndarray
    coordinate_body: np.ndarray
    stack: np.ndarray

    def joint_of(self, body: str) -> int:
        """The joint carrying ``body`` (−1 for the world)."""
        return -1 if body == WORLD else int(self.body_joint[self.body_names.index(body)])

    def on_path(self, body: str) -> np.ndarray:
        """(n,) bool: the joints whose motion moves ``body`` (all False for the world)."""
        k = self.joint_of(body)
        return np.zeros(self.n, dtype=np.bool_) if k < 0 else self.ancestor_or_self[:, k].copy()

    @cached_property
    def kernel(self) -> KinematicTree:
        """The same tree with writable copies of the arrays, for the compiled kernels (numba
        dispatches read-only arrays more slowly). Never modify them."""
        if self.parent.flags.writeable:
            return self
        copies = {
            f.name: np.array(getattr(self, f.name))
            for f in dataclasses.fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }
        return dataclasses.replace(self, **copies)

    @cached_property
    def kernel_arguments(self) -> tuple:
        """(order, parent, frame, axis, kind): the arguments of
        :func:`drake_cable.kernels.kinematics.joint_kinematics` after q, from the :attr:`kernel`
        copies: ``frame`` (n, 3, 4) is [rotation | location] and ``kind`` (n,) int64 is 1 for a
        revolute joint, 0 for a prismatic one, plus 2 where ``rotated``."""
        k = self.kernel
        frame = np.concatenate([k.rotation, k.location[:, :, None]], axis=2)
        kind = k.revolute.astype(np.int64) + 2 * k.rotated.astype(np.int64)
        return (k.order, k.parent, frame, k.axis, kind)


def build_kinematic_tree(spec: RobotSpec) -> KinematicTree:
    """The kinematic tree of a validated model."""
    n = spec.n
    starts, start = {}, 0
    for body in spec.bodies:
        starts[body.name] = start
        start += body.joint.dofs
    body_joint = {
        b.name: starts[b.name] + JOINT_TYPES[b.joint.type][-1][2] for b in spec.bodies
    }  # the child of a stack's last joint is the body
    parent = np.full(n, -1, dtype=np.int64)
    rotation = np.tile(np.eye(3), (n, 1, 1))
    rotated = np.zeros(n, dtype=np.bool_)
    location = np.zeros((n, 3))
    axis = np.zeros((n, 3))
    revolute = np.zeros(n, dtype=np.bool_)
    coordinate_body = np.zeros(n, dtype=np.int64)
    stack_position = np.zeros(n, dtype=np.int64)
    for index, body in enumerate(spec.bodies):
        joint = body.joint
        previous = -1 if joint.parent == WORLD else body_joint[joint.parent]
        for i, (kind, letter, coordinate) in enumerate(JOINT_TYPES[joint.type]):
            k = starts[body.name] + coordinate
            axis[k] = _UNIT[letter] if letter is not None else joint.axis
            revolute[k] = kind == "R"
            coordinate_body[k] = index
            stack_position[k] = i
            parent[k] = previous
            if i == 0:
                location[k] = joint.location
                rotation[k] = joint.rotation
                rotated[k] = joint.rotated
            previous = k
    order, done = [], set()
    while len(order) < n:  # parents first
        for k in range(n):
            if k not in done and (parent[k] < 0 or parent[k] in done):
                order.append(k)
                done.add(k)
    ancestor_or_self = np.zeros((n, n), dtype=np.bool_)
    for k in range(n):
        j = k
        while j >= 0:
            ancestor_or_self[j, k] = True
            j = parent[j]
    return KinematicTree(
        n=n,
        parent=_frozen(parent),
        rotation=_frozen(rotation),
        rotated=_frozen(rotated),
        location=_frozen(location),
        axis=_frozen(axis),
        revolute=_frozen(revolute),
        order=_frozen(np.array(order, dtype=np.int64)),
        ancestor_or_self=_frozen(ancestor_or_self),
        body_names=tuple(b.name for b in spec.bodies),
        body_joint=_frozen(np.array([body_joint[b.name] for b in spec.bodies], dtype=np.int64)),
        coordinate_body=_frozen(coordinate_body),
        stack=_frozen(stack_position),
    )
