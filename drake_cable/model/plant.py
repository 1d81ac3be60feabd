"""Build a Drake ``MultibodyPlant`` from a validated :class:`~drake_cable.model.schema.RobotSpec`.

Every joint becomes a stack of single-DoF revolute/prismatic joints through massless bodies
(DESIGN.md, Conventions; the stacks and their frames are the robot's
:class:`~drake_cable.model.kinematic_tree.KinematicTree`), so v = q̇ for every coordinate. A
joint's fixed frame rotation and location make the ``FixedOffsetFrame`` its first single-DoF
joint is attached to; its axis is given in that frame. The plant has no joint limits (the
model's limits are data for the controller), no joint damping, and gravity is 9.81 m/s² along
world −z.

Drake numbers coordinates by tree topology, not by creation order; :class:`PlantInfo` holds
the permutation between the model file's order and Drake's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    RevoluteJoint,
    RigidBody,
    RotationalInertia,
    SpatialInertia,
)

from drake_cable.errors import ModelError
from drake_cable.model.joint_types import JOINT_TYPES
from drake_cable.model.kinematic_tree import KinematicTree, build_kinematic_tree
from drake_cable.model.schema import WORLD, BodySpec, RobotSpec


@dataclass
class PlantInfo:
    """A finalized plant and how the model's coordinates map onto it.

    Attributes:
        plant: the finalized ``MultibodyPlant``.
        bodies: model body name → Drake ``RigidBody`` (``"world"`` included).
        joints: the single-DoF Drake joints in model coordinate order.
        q_index: Drake position index of each model coordinate (q_drake[q_index] = q_model).
        v_index: Drake velocity index of each model coordinate.
        identity: True when both orders coincide (then no permutation is applied).
    """

    plant: MultibodyPlant
    bodies: dict[str, RigidBody]
    joints: list
    q_index: np.ndarray
    v_index: np.ndarray
    identity: bool

    def to_drake_q(self, q_model: np.ndarray) -> np.ndarray:
        if self.identity:
            return np.asarray(q_model, dtype=float)
        out = np.empty(len(self.q_index))
        out[self.q_index] = q_model
        return out

    def to_drake_v(self, v_model: np.ndarray) -> np.ndarray:
        if self.identity:
            return np.asarray(v_model, dtype=float)
        out = np.empty(len(self.v_index))
        out[self.v_index] = v_model
        return out

    def from_drake_q(self, q_drake: np.ndarray) -> np.ndarray:
        """Model order of a Drake-order q (or of each row of a (k, nq) array)."""
        return q_drake if self.identity else q_drake[..., self.q_index]

    def from_drake_v(self, v_drake: np.ndarray) -> np.ndarray:
        """Model order of a Drake-order v (or of each row of a (k, nv) array)."""
        return v_drake if self.identity else v_drake[..., self.v_index]


def _spatial_inertia(spec: RobotSpec, body: BodySpec) -> SpatialInertia:
    if body.mass == 0.0:
        return SpatialInertia.Zero()
    I = body.inertia
    rot = RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
    try:
        return SpatialInertia.MakeFromCentralInertia(body.mass, body.com, rot)
    except Exception as exc:  # the loader accepts only what Drake accepts; a guard
        reason = " ".join(str(exc).split())
        raise ModelError(spec.source, f"body {body.name!r}.inertia", f"Drake rejects it: {reason}") from None


def build_plant(spec: RobotSpec, time_step: float = 0.0, tree: KinematicTree | None = None) -> PlantInfo:
    """Build and finalize the plant of ``spec``.

    Args:
        spec: a validated robot model.
        time_step: 0 for a continuous plant, else the discrete plant's step [s].
        tree: the model's kinematic tree (built from ``spec`` if not given).
    """
    tree = build_kinematic_tree(spec) if tree is None else tree
    plant = MultibodyPlant(time_step)
    bodies: dict[str, RigidBody] = {WORLD: plant.world_body()}
    joints: list = [None] * spec.n
    start, starts = 0, {}
    for body in spec.bodies:
        starts[body.name] = start
        start += body.joint.dofs
    # Parents must exist before children: add in tree order (the spec is validated acyclic).
    pending = list(spec.bodies)
    while pending:
        progressed = False
        for body in list(pending):
            if body.joint.parent not in bodies:
                continue
            parent = bodies[body.joint.parent]
            joint = body.joint
            X_PF = (
                RigidTransform(RotationMatrix(joint.rotation), joint.location)
                if joint.rotated
                else RigidTransform(joint.location)
            )
            frame = plant.AddFrame(FixedOffsetFrame(f"{body.name}.joint_frame", parent.body_frame(), X_PF))
            stack = JOINT_TYPES[joint.type]
            for i, (kind, letter, coordinate) in enumerate(stack):
                last = i == len(stack) - 1
                label = kind + (letter or "")
                child = plant.AddRigidBody(
                    body.name if last else f"{body.name}::{label}",
                    _spatial_inertia(spec, body) if last else SpatialInertia.Zero(),
                )
                k = starts[body.name] + coordinate
                joint_type = RevoluteJoint if kind == "R" else PrismaticJoint
                joints[k] = plant.AddJoint(
                    joint_type(f"{body.name}.{label}", frame, child.body_frame(), np.array(tree.axis[k]))
                )
                frame = child.body_frame()
            bodies[body.name] = child
            pending.remove(body)
            progressed = True
        if not progressed:  # unreachable for a validated spec
            raise RuntimeError("joint tree is not connected to the world")
    plant.Finalize()
    q_index = np.array([j.position_start() for j in joints], dtype=int)
    v_index = np.array([j.velocity_start() for j in joints], dtype=int)
    identity = bool(np.array_equal(q_index, np.arange(len(joints))) and np.array_equal(v_index, q_index))
    return PlantInfo(plant, bodies, joints, q_index, v_index, identity)
