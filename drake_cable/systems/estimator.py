"""`ForwardKinematicsEstimator`: the joint state [q; q̇] from measured cable lengths and encoders.

Inputs:
    ``lengths``: (m,) measured cable lengths [m] (e.g. :class:`~drake_cable.systems.sensors.CableLengthSensor`).
    ``encoders``: values of the known coordinates (the complement of ``unknown``, increasing
        model index; by default the directly actuated coordinates, as
        :class:`~drake_cable.systems.sensors.JointEncoders` outputs them). Omitted when there
        are no known coordinates (e.g. BMArm).
Outputs:
    ``state_estimate``: [q; q̇] (2n), model order.
    ``diagnostics``: [FK residual ‖l(q) − l_meas‖ [m], FK iterations, converged (1/0)].

No one-tick delay. The controller and the estimator both update periodically at the same
times, and Drake computes all discrete updates of one time from the same (pre-update) context.
A discrete-state estimator would therefore hand the controller the estimate of the previous
sample. Here the outputs are computed **on demand** from the current inputs and the discrete
state, which holds the previous sample (q_{k−1}, q̇_{k−1}, t_{k−1}):

    q_k = FK(lengths, warm start q_{k−1}, encoders)
    q̇_k = q̇_{k−1} + α ((q_k − q_{k−1}) / Δt − q̇_{k−1}),   α = Δt / (τ + Δt),   Δt = t − t_{k−1}

(τ = ``velocity_filter_tau``; τ = 0 gives the plain backward difference). At the first sample
(no previous sample: t_{k−1} < 0, the initial value is −period) q̇ = 0. If the output is
evaluated again at the time of the stored sample (Δt = 0) the stored velocity is returned.
Both outputs read one cache entry, so a step costs one FK solve however many ports are
evaluated. A periodic discrete update (``period``, offset 0) stores the value of that same
cache entry, so the stored sample is exactly what the controller read at that time.

Velocity choice. The alternative q̇ = L⁺ l̇ needs l̇, which is not measured either: it
would come from differencing the noisy lengths, so it has the same noise amplification as
differencing q (to first order the two are the same). But it is only a linearisation at one
end of the interval, cannot give the encoder coordinates (whose L columns are zero), and needs a
second pseudo-inverse per step. Differencing the FK solutions is consistent with the reported
q by construction (integrating q̇ over the samples reproduces q), treats the cable-driven and
encoder coordinates alike, and costs nothing. The first-order filter trades the σ/Δt noise
of a plain difference for a lag τ.

If FK does not converge the output still carries the best estimate and ``converged`` = 0;
the run loop decides what to do with that. Non-finite coordinates (e.g. from NaN encoder
values) hold their previous estimate, so the stored state never becomes NaN. The estimator never raises for numerical trouble.

The discrete state is [q_{k−1}; q̇_{k−1}; t_{k−1}] (2n + 1), initially [q_initial; 0; −period].
``q_initial`` (the robot's initial configuration) is also the first FK warm start. The
simulation is assumed to start at t = 0 (t ≥ 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from drake_cable.model.forward_kinematics import ForwardKinematics
from drake_cable.model.robot import CableRobot

__all__ = ["ESTIMATOR_FIELDS", "EstimatorDiagnostics", "ForwardKinematicsEstimator"]

#: Names of the entries of the ``diagnostics`` output, in order.
ESTIMATOR_FIELDS = ("residual", "iterations", "converged")
#: A named view of the ``diagnostics`` output (and of a trace's ``estimator`` columns, transposed).
EstimatorDiagnostics = namedview("EstimatorDiagnostics", ESTIMATOR_FIELDS)


@dataclass
class _Estimate:
    state: np.ndarray  # (2n,) [q; q̇]
    diagnostics: np.ndarray  # (3,)


class ForwardKinematicsEstimator(LeafSystem):
    """See the module docstring.

    Args:
        robot: the robot.
        period: sample period [s] (the controller's period).
        q_initial: (n,) initial configuration, model order: the first FK warm start.
        velocity_filter_tau: time constant of the first-order velocity filter [s] (0: plain difference).
        unknown: coordinates solved from the lengths (default ``robot.cable_driven_coordinates``).
        max_iterations: FK iteration bound per sample.
    """

    def __init__(
        self,
        robot: CableRobot,
        period: float,
        *,
        q_initial,
        velocity_filter_tau: float = 0.0,
        unknown=None,
        max_iterations: int = 20,
    ):
        super().__init__()
        self.period = float(period)
        if not (np.isfinite(self.period) and self.period > 0.0):
            raise ValueError(f"period must be > 0, got {period}")
        self.tau = float(velocity_filter_tau)
        if not (np.isfinite(self.tau) and self.tau >= 0.0):
            raise ValueError(f"velocity_filter_tau must be finite and >= 0, got {velocity_filter_tau}")
        q0 = np.asarray(q_initial, dtype=float).reshape(-1)
        if q0.shape != (robot.n,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"q_initial must be a finite vector of {robot.n} entries, got {q0.shape}")
        self.fk = ForwardKinematics(robot, unknown=unknown, max_iterations=max_iterations)
        self._n = n = robot.n
        self._lengths = self.DeclareVectorInputPort("lengths", robot.m)
        self._encoders = (
            self.DeclareVectorInputPort("encoders", len(self.fk.known)) if len(self.fk.known) else None
        )
        self._xd = self.DeclareDiscreteState(np.concatenate([q0, np.zeros(n), [-self.period]]))
        prerequisites = {self.time_ticket(), self.all_input_ports_ticket(), self.xd_ticket()}
        self._cache = self.DeclareCacheEntry(
            "forward kinematics estimate",
            ValueProducer(
                allocate=lambda: AbstractValue.Make(
                    _Estimate(np.zeros(2 * n), np.zeros(len(ESTIMATOR_FIELDS)))
                ),
                calc=self._calc_estimate,
            ),
            prerequisites,
        )
        ticket = {self._cache.ticket()}
        self.DeclareVectorOutputPort(
            "state_estimate", BasicVector(2 * n), self._calc_state, prerequisites_of_calc=ticket
        )
        self.DeclareVectorOutputPort(
            "diagnostics",
            BasicVector(len(ESTIMATOR_FIELDS)),
            self._calc_diagnostics,
            prerequisites_of_calc=ticket,
        )
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        #: FK solves performed (for tests and benchmarks)
        self.solve_count = 0

    # ------------------------------------------------------------------ computation

    def _calc_estimate(self, context, value) -> None:
        n = self._n
        xd = context.get_discrete_state(self._xd).get_value()
        q_prev, v_prev, t_prev = xd[:n], xd[n : 2 * n], float(xd[2 * n])
        t = context.get_time()
        encoders = None if self._encoders is None else self._encoders.Eval(context)
        result = self.fk.solve(self._lengths.Eval(context), q_prev, encoders)
        self.solve_count += 1
        q = result.q
        if not np.all(np.isfinite(q)):  # e.g. NaN encoders: hold those coordinates
            q = np.where(np.isfinite(q), q, q_prev)
        dt = t - t_prev
        if t_prev < 0.0:
            v = np.zeros(n)
        elif dt <= 1e-9 * self.period:  # re-evaluation at the stored sample's time
            v = v_prev.copy()
        else:
            alpha = dt / (self.tau + dt)
            v = v_prev + alpha * ((q - q_prev) / dt - v_prev)
        value.set_value(
            _Estimate(
                np.concatenate([q, v]),
                np.array([result.residual, float(result.iterations), 1.0 if result.converged else 0.0]),
            )
        )

    def estimate(self, context) -> _Estimate:
        """The (cached) estimate at ``context`` (this system's context)."""
        return self._cache.Eval(context)

    def _calc_state(self, context, output) -> None:
        output.SetFromVector(self._cache.Eval(context).state)

    def _calc_diagnostics(self, context, output) -> None:
        output.SetFromVector(self._cache.Eval(context).diagnostics)

    def _update(self, context, discrete_state) -> None:
        est = self._cache.Eval(context)
        discrete_state.get_mutable_vector(self._xd).SetFromVector(
            np.concatenate([est.state, [context.get_time()]])
        )
