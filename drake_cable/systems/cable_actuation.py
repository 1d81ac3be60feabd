"""`CableActuation`: the LeafSystem that turns actuation a = [f; τ] into forces on the plant.

pydrake cannot subclass ``ForceElement`` (drake#12251), so cables are a LeafSystem feeding
the plant's force input ports, as Drake's own ``Propeller`` and ``Wing`` do.

Inputs:
    ``plant_state``: the plant's state [q; v] in Drake order (connect ``plant.get_state_output_port()``).
    ``actuation``: a = [f (m cable tensions, N); τ (p joint efforts)], model order.
Outputs:
    ``spatial_forces``: list of ``ExternallyAppliedSpatialForce`` (``force_mode="spatial"``):
        the cable tensions summed into one wrench per body, about the body origin.
    ``generalized_forces``: (nv,) Drake order. ``force_mode="spatial"``: A τ only;
        ``force_mode="generalized"``: −Lᵀ f + A τ.

Tensions below zero are clamped to zero (cables pull only); non-finite actuation is replaced
by zero so that a broken command can never inject NaN into the plant.

The two force modes apply the same generalised force (tested); ``spatial`` needs only body
poses, ``generalized`` needs the cable Jacobian too and is slower (``drake-cable bench model``).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_cable.model.robot import CableRobot

FORCE_MODES = ("spatial", "generalized")
_ZERO3 = np.zeros(3)


class CableActuation(LeafSystem):
    """Applies −Lᵀ f + A τ to a plant built from ``robot``'s model (see module docstring)."""

    def __init__(self, robot: CableRobot, force_mode: str = "spatial"):
        super().__init__()
        if force_mode not in FORCE_MODES:
            raise ValueError(f"force_mode must be one of {FORCE_MODES}, got {force_mode!r}")
        # Kinematics run on the robot's own plant with a private context; the simulated plant
        # is built from the same model, so their coordinates coincide.
        self._plant = robot.plant
        self._ctx = self._plant.CreateDefaultContext()
        self._routing = robot.cables
        # Compiled kinematics of the robot's joint tree (model order) for the cable geometry.
        self._kinematics = robot._kin
        self._group_joint = robot._group_joint
        self._q_index = None if robot.info.identity else robot.info.q_index
        self._forces = []  # one force per body carrying attachments, updated in place
        for body in robot.cables.group_bodies:
            esf = ExternallyAppliedSpatialForce()
            esf.body_index = body.index()
            esf.p_BoBq_B = _ZERO3
            self._forces.append(esf)
        self._mode = force_mode
        self._m = robot.m
        self._nq = self._plant.num_positions()
        nv = self._plant.num_velocities()
        self._A_drake = np.zeros((nv, robot.p))
        self._A_drake[robot.info.v_index[robot.actuated_coordinates], np.arange(robot.p)] = 1.0
        self._state = self.DeclareVectorInputPort("plant_state", self._nq + nv)
        self._actuation = self.DeclareVectorInputPort("actuation", robot.m + robot.p)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial,
        )
        prerequisites = (
            {self.input_port_ticket(self._actuation.get_index())}
            if force_mode == "spatial"
            else {self.all_input_ports_ticket()}
        )
        self.DeclareVectorOutputPort(
            "generalized_forces", BasicVector(nv), self._calc_generalized, prerequisites_of_calc=prerequisites
        )

    def _tensions_and_efforts(self, context) -> tuple[np.ndarray, np.ndarray]:
        a = self._actuation.Eval(context)
        a = np.where(np.isfinite(a), a, 0.0)
        return np.maximum(a[: self._m], 0.0), a[self._m :]

    def _calc_spatial(self, context, output) -> None:
        if self._mode != "spatial":
            output.set_value([])
            return
        f = self._actuation.Eval(context)[: self._m]  # the kernel drops f <= 0 and NaN
        q = self._state.Eval(context)[: self._nq]
        if self._q_index is not None:
            q = q[self._q_index]
        wrenches = self._routing.wrenches_at(q, self._kinematics, self._group_joint, f)
        forces = self._forces
        for esf, w in zip(forces, wrenches):
            esf.F_Bq_W = SpatialForce(w[:3], w[3:])
        output.set_value(forces)

    def _calc_generalized(self, context, output) -> None:
        f, tau = self._tensions_and_efforts(context)
        gen = self._A_drake @ tau
        if self._mode == "generalized":
            x = self._state.Eval(context)
            self._plant.SetPositions(self._ctx, x[: self._nq])
            L = self._routing.jacobian(self._ctx)
            gen = gen - L.T @ f
        output.SetFromVector(gen)
