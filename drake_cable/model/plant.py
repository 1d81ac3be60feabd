"""Build a Drake ``MultibodyPlant`` from a validated :class:`~drake_cable.model.schema.RobotSpec`.

Every joint becomes a stack of single-DoF revolute/prismatic joints through massless bodies
(DESIGN.md, Conventions), so v = q̇ for every coordinate. The plant has no joint limits (the
model's limits are data for the controller) and gravity is 9.81 m/s² along world −z.

Drake numbers coordinates by tree topology, not by creation order; :class:`PlantInfo` holds
the permutation between the model file's order and Drake's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    RevoluteJoint,
    RigidBody,
    RotationalInertia,
    SpatialInertia,
)

from drake_cable.model.schema import JOINT_TYPES, WORLD, RobotSpec

_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}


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
        return q_drake if self.identity else q_drake[self.q_index]

    def from_drake_v(self, v_drake: np.ndarray) -> np.ndarray:
        return v_drake if self.identity else v_drake[self.v_index]


def _spatial_inertia(mass: float, com: np.ndarray, inertia: np.ndarray) -> SpatialInertia:
    if mass == 0.0:
        return SpatialInertia.Zero()
    rot = RotationalInertia(
        inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]
    )
    return SpatialInertia.MakeFromCentralInertia(mass, com, rot)


def build_plant(spec: RobotSpec, time_step: float = 0.0) -> PlantInfo:
    """Build and finalize the plant of ``spec``.

    Args:
        spec: a validated robot model.
        time_step: 0 for a continuous plant, else the discrete plant's step [s].
    """
    plant = MultibodyPlant(time_step)
    bodies: dict[str, RigidBody] = {WORLD: plant.world_body()}
    joints_by_body: dict[str, list] = {}
    # Parents must exist before children: add in tree order (the spec is validated acyclic).
    pending = list(spec.bodies)
    while pending:
        progressed = False
        for body in list(pending):
            if body.joint.parent not in bodies:
                continue
            parent = bodies[body.joint.parent]
            frame = plant.AddFrame(
                FixedOffsetFrame(
                    f"{body.name}.joint_frame", parent.body_frame(), RigidTransform(body.joint.location)
                )
            )
            stack = JOINT_TYPES[body.joint.type]
            created = []
            for i, (kind, axis) in enumerate(stack):
                last = i == len(stack) - 1
                child = plant.AddRigidBody(
                    body.name if last else f"{body.name}::{kind}{axis}",
                    _spatial_inertia(body.mass, body.com, body.inertia) if last else SpatialInertia.Zero(),
                )
                joint_type = RevoluteJoint if kind == "R" else PrismaticJoint
                created.append(
                    plant.AddJoint(
                        joint_type(f"{body.name}.{kind}{axis}", frame, child.body_frame(), _AXES[axis])
                    )
                )
                frame = child.body_frame()
            bodies[body.name] = child
            joints_by_body[body.name] = created
            pending.remove(body)
            progressed = True
        if not progressed:  # unreachable for a validated spec
            raise RuntimeError("joint tree is not connected to the world")
    plant.Finalize()
    joints = [j for body in spec.bodies for j in joints_by_body[body.name]]
    q_index = np.array([j.position_start() for j in joints], dtype=int)
    v_index = np.array([j.velocity_start() for j in joints], dtype=int)
    identity = bool(np.array_equal(q_index, np.arange(len(joints))) and np.array_equal(v_index, q_index))
    return PlantInfo(plant, bodies, joints, q_index, v_index, identity)
