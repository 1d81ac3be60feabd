"""`ReactiveController`: the tri-space reactive controller as a Drake LeafSystem.

A periodic discrete update at the control rate runs one :class:`~drake_cable.control.reactive.ReactiveLaw`
tick and holds its actuation until the next tick (the output ports read discrete state, a
zero-order hold by construction).

Inputs:
    ``state_estimate``: [q; q̇] (2n), model order.
    ``reference``: [x_d; ẋ_d; ẍ_d] (3r), see :mod:`drake_cable.trajectories`.
Outputs:
    ``actuation``: a = [f; τ] (m+p), model order, held between ticks.
    ``diagnostics``: the vector named by :data:`~drake_cable.control.diagnostics.ControllerDiagnostics`.
Parameters (in the Context, so one diagram serves many runs):
    θ = [d_1..d_n, ln α, ln β] (numeric parameter 0); β = 0 is θ[n+1] = −∞.

When a tick fails (infeasible QP, solver failure, non-finite input) the previous actuation is
held and the failure is reported in ``diagnostics`` (status ≠ 0); the controller never raises.
The actuation before the first tick is ``initial_actuation`` (by default the minimum-norm static
actuation at the model's q_initial, else the lower bounds). ``posture`` is the null-space term's
q_P when the settings give none (the run's start pose; default the model's q_initial).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_cable.config.controller import ControllerSettings
from drake_cable.control.diagnostics import DIAGNOSTIC_FIELDS, OK
from drake_cable.control.reactive import ReactiveLaw


class ReactiveController(LeafSystem):
    """See the module docstring."""

    def __init__(
        self,
        robot,
        settings: ControllerSettings,
        theta: np.ndarray,
        initial_actuation: np.ndarray | None = None,
        posture: np.ndarray | None = None,
    ):
        super().__init__()
        self.law = ReactiveLaw(robot, settings, posture)
        n = robot.n
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (n + 2,):
            raise ValueError(f"theta must have n + 2 = {n + 2} entries, got {theta.shape}")
        if initial_actuation is None:
            a_min, a_max = robot.actuation_bounds()
            initial_actuation = np.clip(np.where(np.isfinite(a_min), a_min, 0.0), a_min, a_max)
        self.period = self.law.period
        self._n = n
        self._state = self.DeclareVectorInputPort("state_estimate", 2 * n)
        self._reference = self.DeclareVectorInputPort("reference", 3 * robot.r)
        self._theta_index = self.DeclareNumericParameter(BasicVector(theta))
        self._a = self.DeclareDiscreteState(np.asarray(initial_actuation, dtype=float))
        self._diag = self.DeclareDiscreteState(len(DIAGNOSTIC_FIELDS))
        self.DeclareStateOutputPort("actuation", self._a)
        self.DeclareStateOutputPort("diagnostics", self._diag)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)

    def set_theta(self, context, theta: np.ndarray) -> None:
        """Set θ in this system's context (use ``GetMyMutableContextFromRoot`` for a diagram)."""
        context.get_mutable_numeric_parameter(self._theta_index).SetFromVector(np.asarray(theta, dtype=float))

    def get_theta(self, context) -> np.ndarray:
        return context.get_numeric_parameter(self._theta_index).CopyToVector()

    def _update(self, context, discrete_state) -> None:
        # Owned, writeable copies: the compiled kernels then always see the same array types
        # as in the warm-up tick (a read-only parameter view would be another specialisation).
        # A vector input port's ``Eval`` already returns a new owned array (tested), and
        # ``CopyToVector`` the parameter's copy.
        x = self._state.Eval(context)
        n = self._n
        theta = context.get_numeric_parameter(self._theta_index).CopyToVector()
        result = self.law.step(x[:n], x[n:], self._reference.Eval(context), theta, context.get_time())
        if result.status == OK:
            discrete_state.set_value(self._a, result.a)
        discrete_state.set_value(self._diag, result.diagnostics)
