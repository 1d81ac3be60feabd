"""`CableActuation`: the LeafSystem that turns actuation a = [f; τ] into forces on the plant.

pydrake cannot subclass ``ForceElement`` (drake#12251), so cables are a LeafSystem feeding
the plant's force input ports, as Drake's own ``Propeller`` and ``Wing`` do.

Inputs:
    ``plant_state``: the plant's state [q; v] in Drake order (connect ``plant.get_state_output_port()``).
    ``actuation``: a = [f (m cable tensions, N); τ (p joint efforts)], model order.
Outputs:
    ``generalized_forces``: (nv,) Drake order. ``force_mode="generalized"`` (default):
        −Lᵀ f + A τ; ``force_mode="spatial"``: A τ only.
    ``spatial_forces``: list of ``ExternallyAppliedSpatialForce`` (``force_mode="spatial"``; empty
        otherwise): the cable tensions summed into one wrench per body, about the body origin.

Tensions below zero are clamped to zero (cables pull only); non-finite actuation is replaced
by zero so that a broken command can never inject NaN into the plant.

Both modes start from the same compiled kernel (forward kinematics, cable geometry, one wrench
per body); ``generalized`` projects the wrenches on the joint axes (no Jacobian is formed, and
the plant sees one vector), ``spatial`` hands the wrenches to the plant. They apply the same
generalised force (tested to 1e-10); a 1 ms plant step costs 22-51 % less in ``generalized``
mode (``drake-cable bench model``, ``plant_step_*``), so it is the default.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_cable.config.checks import one_of
from drake_cable.config.simulation import FORCE_MODES
from drake_cable.errors import CableGeometryError
from drake_cable.kernels.actuation import ActuationData, applied_generalized_forces
from drake_cable.kernels.cables import cable_wrenches_at
from drake_cable.kernels.entry import compiled_entry
from drake_cable.model.robot import CableRobot

_ZERO3 = np.zeros(3)


def _path_order(order: np.ndarray, path_joints: np.ndarray) -> np.ndarray:
    """The joints of ``order`` (parents first) among ``path_joints`` (``CableTables.path_joints``):
    a parent of such a joint moves the same body, so the subset holds its joints' ancestors."""
    return np.ascontiguousarray(order[np.isin(order, path_joints)], dtype=np.int64)


class CableActuation(LeafSystem):
    """Applies −Lᵀ f + A τ to a plant built from ``robot``'s model (see module docstring)."""

    def __init__(self, robot: CableRobot, force_mode: str = "generalized"):
        super().__init__()
        reason = one_of(force_mode, FORCE_MODES, "force mode")
        if reason:
            raise ValueError(f"force_mode: {reason}")
        # The simulated plant is built from the robot's model, so its coordinates coincide with
        # those of ``robot.plant``; the cable geometry runs on the robot's compiled kinematics
        # (its kinematic tree and cable tables, model order).
        self._plant = robot.plant
        self._robot = robot
        tables = robot.cable_tables.kernel  # writable copies: numba dispatches them faster
        self._tree = robot.kinematic_tree.kernel_arguments
        self._tables = tables.geometry_arguments
        self._group_joint = tables.group_joint
        self._group_on_path = tables.group_on_path
        self._v_index = np.asarray(robot.info.v_index, dtype=np.int64)
        self._q_index = None if robot.info.identity else robot.info.q_index
        self._q_index_all = np.asarray(robot.info.q_index, dtype=np.int64)
        self._no_state = np.zeros(0)  # spatial mode: A τ does not depend on the state
        self._actuated_v = self._v_index[np.asarray(robot.actuated_coordinates, dtype=np.int64)]
        self._forces = []  # one force per body carrying attachments, updated in place
        for name in tables.group_bodies:
            esf = ExternallyAppliedSpatialForce()
            esf.body_index = robot.info.bodies[name].index()
            esf.p_BoBq_B = _ZERO3
            self._forces.append(esf)
        self._with_cables = force_mode == "generalized"  # −Lᵀf on the generalized-force port
        n, G, N, S = robot.n, len(tables.group_joint), len(tables.point_kind), len(tables.segment_start)
        self._data = ActuationData(
            self._q_index_all,
            self._v_index,
            self._actuated_v,
            robot.m,
            self._with_cables,
            *self._tree,
            _path_order(self._tree[0], tables.path_joints),
            tables.group_joint,
            tables.group_on_path,
            *self._tables[:-1],
            np.zeros(n),
            np.zeros((n, 3, 3)),
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.zeros((G, 3, 4)),
            np.zeros((N, 3)),
            np.zeros((S, 3)),
            np.zeros(S),
            np.zeros(robot.m),
            np.zeros((G, 6)),
            np.zeros(n),
        )
        self._m = robot.m
        self._nq = self._plant.num_positions()
        nv = self._plant.num_velocities()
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
        # The output's calc runs at every integrator stage (two per 1 ms RK2 step), so it does
        # as little Python as it can: the kernel's compiled entry point for the argument types
        # it is always called with (the inputs' ``Eval`` copies and the output's own vector are
        # C-contiguous float64 arrays, tested), the ports' bound ``Eval`` methods.
        self._kernel = compiled_entry(
            applied_generalized_forces,
            self._data,
            np.zeros(self._nq + nv),
            np.zeros(robot.m + robot.p),
            np.zeros(nv),
        )
        self._eval_state = self._state.Eval
        self._eval_actuation = self._actuation.Eval
        self.DeclareVectorOutputPort(
            "generalized_forces",
            BasicVector(nv),
            self._calc_generalized if self._with_cables else self._calc_efforts,
            prerequisites_of_calc=prerequisites,
        )

    def _calc_spatial(self, context, output) -> None:
        if self._with_cables:  # generalized mode: the cables act through the vector port
            output.set_value([])
            return
        f = self._actuation.Eval(context)[: self._m]  # the kernel drops f <= 0 and NaN
        q = self._state.Eval(context)[: self._nq]
        if self._q_index is not None:
            q = q[self._q_index]
        wrenches = cable_wrenches_at(q, self._tree, self._group_joint, self._tables, f)
        if not np.all(np.isfinite(wrenches)):
            self._raise_undefined(context)
        forces = self._forces
        for esf, w in zip(forces, wrenches):
            esf.F_Bq_W = SpatialForce(w[:3], w[3:])
        output.set_value(forces)

    def _calc_generalized(self, context, output) -> None:
        """−Lᵀf + Aτ (generalized mode)."""
        if not self._kernel(
            self._data, self._eval_state(context), self._eval_actuation(context), output.get_mutable_value()
        ):
            self._raise_undefined(context)

    def _calc_efforts(self, context, output) -> None:
        """Aτ alone (spatial mode: the cables act through the spatial-force port)."""
        if not self._kernel(
            self._data, self._no_state, self._eval_actuation(context), output.get_mutable_value()
        ):
            self._raise_undefined(context)

    def _raise_undefined(self, context) -> None:
        """Non-finite cable forces come from a non-finite plant state (the simulation diverged)
        or from undefined cable geometry (an attachment inside a swivel pulley's radius, a
        zero-length segment): say which, with q."""
        x = np.asarray(self._state.Eval(context))
        if not np.all(np.isfinite(x)):
            raise RuntimeError(
                "cable forces are not finite: the plant state is not finite (the simulation diverged)"
            )
        q = x[: self._nq] if self._q_index is None else x[: self._nq][self._q_index]
        problem = self._robot.geometry_problem(q)
        raise CableGeometryError(
            f"cable forces are not finite: {problem}"
            if problem is not None
            else "cable forces are not finite: the cable geometry is undefined at q = "
            f"{np.array2string(q, precision=4, separator=', ')} (model order)"
        )
