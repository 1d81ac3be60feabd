"""The math of one reactive control tick (TCST 2023 §IV-V, Algorithm 2), free of the systems
framework so that it can be tested alone.

Given the state (q, q̇), the reference [x_d; ẋ_d; ẍ_d] and θ = [d_1..d_n, ln α, ln β]:

1. model terms at (q, q̇) (the compiled kinematics and, where they cover the robot, dynamics;
   else M, C, G from Drake's plant: ``CableRobot.update_tick_terms``), into the law's own
   :class:`~drake_cable.model.tick_terms.TickTerms`;
2. tracking: e, b and q̈_T (:mod:`~drake_cable.control.tracking`);
3. avoidance: each function's q̈_a, weight and hard row; q̈_A = Σ w_i q̈_a,i;
4. further cost terms: the null-space damping / posture term when its weight is > 0
   (:mod:`~drake_cable.control.null_space`);
5. the QP in z = [q̈; a] (:mod:`~drake_cable.control.qp`), solved by a backend
   (:mod:`~drake_cable.control.solvers`).

Steps 1-3 and the QP's arrays are one compiled call
(:func:`drake_cable.kernels.reactive_tick.prepare_tick`) on arrays the law allocates once;
each avoidance function fills its slot there, and :meth:`ReactiveLaw.avoidance_results` reads
the last tick's slots back as :class:`~drake_cable.control.avoidance.AvoidanceResult`. Where the
compiled dynamics do not cover the robot, steps 1 and 2-3 are two calls with Drake's M, C, G
between them. What is left in Python is the cost terms, the solver call and the result. A
failed solve or a non-finite input is reported (status and reason), never raised.

The manipulability term needs cable-driven coordinates (K(q) is a property of their cable
Jacobian): on a robot with none (no cables, or every joint motor-driven, p = n) it is left out
and :attr:`ReactiveLaw.notes` says so; such a robot runs on its joint efforts alone.
"""

import math
import time
from dataclasses import dataclass

import numpy as np

from drake_cable.config.controller import ControllerSettings
from drake_cable.control.avoidance import AvoidanceResult, AvoidanceSlots
from drake_cable.control.diagnostics import (
    DIAGNOSTIC_INDEX,
    FAILED,
    GEOMETRY,
    NONFINITE,
    OK,
    STATUS_NAMES,
    new_diagnostics,
)
from drake_cable.control.interference import InterferenceAvoidance
from drake_cable.control.joint_limits import JointLimitAvoidance
from drake_cable.control.manipulability import ManipulabilityAvoidance
from drake_cable.control.null_space import NullSpaceDamping
from drake_cable.control.qp import ReactiveQP
from drake_cable.control.solvers import make_backend
from drake_cable.kernels.entry import compiled_entry
from drake_cable.kernels.qp import all_finite3
from drake_cable.kernels.reactive_tick import NONFINITE_INPUT, UNDEFINED_GEOMETRY, TickPlan, prepare_tick
from drake_cable.kernels.tracking import PLAIN, POSE, SUBSET, tracking_data

__all__ = ["ReactiveLaw", "StepResult"]

_STATUS, _SOLVER_FLAG, _SOLVE_TIME, _TICK_TIME = (
    DIAGNOSTIC_INDEX[k] for k in ("status", "solver_flag", "solve_time", "tick_time")
)
_HARD_ROWS, _ITERATIONS, _EOM_RESIDUAL = (
    DIAGNOSTIC_INDEX[k] for k in ("hard_rows_active", "qp_iterations", "eom_residual")
)
_TRACKING_ERROR, _ORIENTATION_ERROR = (DIAGNOSTIC_INDEX[k] for k in ("tracking_error", "orientation_error"))
#: The avoidance functions in the order the compiled tick evaluates them (its arguments).
_COMPILED_ORDER = (InterferenceAvoidance, JointLimitAvoidance, ManipulabilityAvoidance)


def _gains(values, r: int, name: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 1:
        arr = np.full(r, arr[0])
    if arr.shape != (r,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected 1 or {r} finite values, got {list(values)}")
    return arr


@dataclass(slots=True)
class StepResult:
    """One tick's outcome: actuation a (m+p), q̈ (n), status, reason, diagnostics vector (new
    arrays; :meth:`ReactiveLaw.avoidance_results` has the tick's avoidance terms)."""

    a: np.ndarray
    qdd: np.ndarray
    status: int
    reason: str
    diagnostics: np.ndarray


class ReactiveLaw:
    """The reactive controller's tick, for one robot and one settings object.

    ``posture``: the null-space term's q_P when its settings give none (the run's start pose;
    default the model's q_initial). ``notes``: terms left out because the robot has no use for
    them (e.g. manipulability without cable-driven coordinates).
    """

    def __init__(self, robot, settings: ControllerSettings, posture=None):
        self.robot = robot
        self.settings = settings
        problems = settings.problems()
        if problems:
            name, reason = problems[0]
            raise ValueError(f"{name}: {reason}")
        self.period = settings.period
        r = robot.r
        space = robot.operational_space
        self.pose = space.is_pose
        # the orientation rows, as commanded_acceleration takes them (True: the pose layout)
        self.orientation = space.tracking_orientation
        self.kp = _gains(settings.kp, r, "kp")
        self.kd = _gains(settings.kd, r, "kd")
        rows = space.orientation_rows
        if space.has_orientation:
            if settings.kp_orientation is not None:
                self.kp[rows] = _gains(settings.kp_orientation, len(rows), "kp_orientation")
            if settings.kd_orientation is not None:
                self.kd[rows] = _gains(settings.kd_orientation, len(rows), "kd_orientation")
        na = robot.m + robot.p
        self.w_inv = 1.0 / _gains(settings.w_q if settings.w_q is not None else [1.0], robot.n, "w_q")
        # the actuation weight and bounds: the compiled tick's own arrays (see the properties)
        self._w_a = _gains(settings.w_a if settings.w_a is not None else [1.0], na, "w_a")
        self._a_min, self._a_max = (np.array(b, dtype=float) for b in robot.actuation_bounds())
        self.form = settings.avoidance_form
        self.avoidances = []
        if settings.interference.enabled:
            self.avoidances.append(
                InterferenceAvoidance(robot, settings.interference, self.period, self.form)
            )
        if settings.joint_limits.enabled:
            self.avoidances.append(JointLimitAvoidance(robot, settings.joint_limits, self.period, self.form))
        self.notes = []
        if settings.manipulability.enabled:
            if robot.m == 0 or len(robot.cable_driven_coordinates) == 0:
                what = (
                    "no cables"
                    if robot.m == 0
                    else "no cable-driven coordinates (every joint is motor-driven)"
                )
                self.notes.append(f"manipulability: left out, {robot.name} has {what}, so K(q) is undefined")
            else:
                self.avoidances.append(
                    ManipulabilityAvoidance(robot, settings.manipulability, self.period, self.form)
                )
        self.pinv_damping = settings.pseudoinverse_damping
        self.costs = []
        if settings.null_space.weight > 0.0:
            self.costs.append(
                NullSpaceDamping(
                    robot, settings.null_space, self.period, self.w_inv, posture, self.pinv_damping
                )
            )
        self._needs_links = settings.interference.enabled
        self.qp = ReactiveQP(robot.n, na, len(self.avoidances))
        self.backend = make_backend(settings.solver)
        self.n_theta = robot.n + 2
        #: why the last tick with status GEOMETRY failed (the cable and its attachments)
        self.last_failure = ""
        # the tick's arrays, allocated once
        self.terms = robot.tick_workspace(link_segments=self._needs_links)
        mode = POSE if space.is_pose else (SUBSET if space.has_orientation else PLAIN)
        self._qdd_T = np.zeros(robot.n)  # q̈_T, written by the tracking kernel
        self._tracking = tracking_data(
            self.kp,
            self.kd,
            mode,
            space.orientation_rows if space.has_orientation else [],
            space.orientation_axes if space.has_orientation else [],
            space.position_rows,
            self.w_inv,
            np.zeros(r),
            np.zeros(r),
            self._qdd_T,
            self.pinv_damping,
        )
        self._no_rotation = np.eye(3)
        # the tick's inputs as the kernels take them: the law's own arrays (copied into at every
        # tick), so that the compiled tick runs through its entry point (no numba dispatch per
        # tick, see drake_cable.kernels.entry)
        self._reference = np.zeros(3 * r)
        self._d = np.zeros(robot.n)
        terms = self.terms
        self._rotation = self._no_rotation if terms.R is None else terms.R
        # the slots in the compiled tick's order; its arguments: each kind's bundle, or None
        self.avoidances.sort(key=lambda f: _COMPILED_ORDER.index(type(f)))
        self._slots = AvoidanceSlots(self.avoidances, robot.n)
        by_kind = {type(f): f.kernel_data for f in self.avoidances}
        bundles = [by_kind.get(kind) for kind in _COMPILED_ORDER]
        self._diag = new_diagnostics()
        self._plan_fresh = new_diagnostics()
        self._plan = TickPlan(
            terms.q,
            terms.v,
            self._reference,
            self._d,
            self._rotation,
            self._a_min,
            self._a_max,
            self._w_a,
            np.zeros(robot.n),
            self._diag,
            self._plan_fresh,
            _TRACKING_ERROR,
            _ORIENTATION_ERROR,
            _HARD_ROWS,
            float(self.period),
            self.form == "caspr",
        )
        # everything prepare_tick takes before (kinematics, α, β): the same objects at every tick
        self._prepare_args = (
            self._plan,
            terms.static,
            terms.buffers,
            self._tracking,
            *bundles,
            self._slots.bundle,
            self.qp.arrays,
        )
        self._prepare = compiled_entry(prepare_tick, *self._prepare_args, True, 0.0, 0.0)
        # M, C, G compiled in the call, else Drake's (update_tick_terms copies them into the
        # workspace), after the inputs' check done here
        self._compiled_model = robot.dynamics_problem is None
        if not self._compiled_model:
            self._inputs_finite = compiled_entry(all_finite3, terms.q, terms.v, self._reference)

    @property
    def a_min(self) -> np.ndarray:
        """(m+p,) lower actuation bounds of the QP (set: copied into the tick's array)."""
        return self._a_min

    @a_min.setter
    def a_min(self, value) -> None:
        self._a_min[:] = value

    @property
    def a_max(self) -> np.ndarray:
        """(m+p,) upper actuation bounds of the QP (set: copied into the tick's array)."""
        return self._a_max

    @a_max.setter
    def a_max(self, value) -> None:
        self._a_max[:] = value

    @property
    def w_a(self) -> np.ndarray:
        """(m+p,) diagonal of the actuation weight W_a (set: copied into the tick's array)."""
        return self._w_a

    @w_a.setter
    def w_a(self, value) -> None:
        self._w_a[:] = value

    def step(
        self, q: np.ndarray, v: np.ndarray, reference: np.ndarray, theta: np.ndarray, t: float = 0.0
    ) -> StepResult:
        """Solve one tick. Returns a NaN actuation with a non-OK status on failure.

        ``q``, ``v``, ``reference`` and ``theta`` are float arrays; ``t`` [s] is the tick's time
        (only a null-space posture path depends on it). The returned arrays are new, the law's
        :attr:`terms` are overwritten by the next tick."""
        t0 = time.perf_counter()
        robot = self.robot
        nz = robot.n + robot.m + robot.p
        terms = self.terms  # the inputs into the law's own arrays (fixed types for the kernels)
        try:  # slice assignment: numpy's copyto (same broadcasting and errors) without its dispatch
            terms.q[:] = q
            terms.v[:] = v
            self._reference[:] = reference
        except (ValueError, TypeError) as exc:
            raise ValueError(
                f"step: q and v need {robot.n} numbers each and the reference {len(self._reference)} "
                f"(x_d, ẋ_d, ẍ_d), got shapes {np.shape(q)}, {np.shape(v)}, {np.shape(reference)}"
            ) from exc
        n = robot.n
        self._d[:] = theta[:n]
        alpha = math.exp(theta[n])
        beta = math.exp(theta[n + 1])
        qp = self.qp
        qp.begin_assembly()
        if self._compiled_model:  # one call from the inputs' check to the QP's arrays
            status, k = self._prepare(*self._prepare_args, True, alpha, beta)
        else:
            status, k = self._prepare_with_drake(alpha, beta)
        diag = self._diag
        if status == NONFINITE_INPUT:
            return self._failed(NONFINITE, "non-finite state or reference", t0, nz)
        if status == UNDEFINED_GEOMETRY:
            self.last_failure = robot.geometry_problem(q) or "non-finite cable lengths or Jacobian"
            return self._failed(GEOMETRY, self.last_failure, t0, nz)
        qp.finish_assembly(k, [term.evaluate(terms, t) for term in self.costs] if self.costs else ())
        sol = self.backend.solve(qp)
        diag[_SOLVER_FLAG] = sol.exit_flag
        diag[_SOLVE_TIME] = sol.solve_time
        diag[_ITERATIONS] = sol.iterations
        if sol.status != OK:
            return self._failed(sol.status, sol.reason, t0, nz)
        finite, residual = qp.check_solution(sol.z)
        if not finite:
            return self._failed(FAILED, f"{self.backend.name}: non-finite solution", t0, nz)
        diag[_EOM_RESIDUAL] = residual
        diag[_TICK_TIME] = time.perf_counter() - t0
        return StepResult(sol.z[n:], sol.z[:n], OK, "", diag.copy())

    def _prepare_with_drake(self, alpha: float, beta: float) -> tuple[int, int]:
        """:func:`~drake_cable.kernels.reactive_tick.prepare_tick` for a robot whose M, C, G come
        from Drake's plant: the inputs' check and the model terms here, then the rest compiled."""
        terms = self.terms
        self._diag[:] = self._plan_fresh  # as the compiled call starts (it does so again)
        if not self._inputs_finite(terms.q, terms.v, self._reference):
            return NONFINITE_INPUT, 0
        self.robot.update_tick_terms(terms, None, None)
        if not terms.cables_finite:
            return UNDEFINED_GEOMETRY, 0
        return self._prepare(*self._prepare_args, False, alpha, beta)

    def avoidance_results(self) -> list[AvoidanceResult]:
        """The last tick's avoidance functions, in order, as :class:`AvoidanceResult` (copies;
        valid after a tick that got past the model terms)."""
        return [self._slots.result(f, i) for i, f in enumerate(self.avoidances)]

    def describe(self, status: int, flag: float) -> str:
        """A failure's reason from its status code and the solver's exit flag."""
        if status == NONFINITE:
            return "non-finite state or reference"
        if status == GEOMETRY:
            return f"undefined cable geometry: {self.last_failure}"
        return (
            f"{STATUS_NAMES.get(int(status), 'unknown status')} ({self.backend.name} exit flag {int(flag)})"
        )

    def _failed(self, status, reason, t0, nz) -> StepResult:
        diag = self._diag
        diag[_STATUS] = status
        diag[_TICK_TIME] = time.perf_counter() - t0
        n = self.robot.n
        nan = np.full(nz, np.nan)
        return StepResult(nan[n:], nan[:n], status, reason, diag.copy())
