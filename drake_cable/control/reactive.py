"""The math of one reactive control tick (TCST 2023 §IV-V, Algorithm 2), free of the systems
framework so that it can be tested alone.

Given the state (q, q̇), the reference [x_d; ẋ_d; ẍ_d] and θ = [d_1..d_n, ln α, ln β]:

1. model terms at (q, q̇) from one context update (``CableRobot.update_tick_terms``, into the
   law's own :class:`~drake_cable.model.tick_terms.TickTerms`);
2. tracking: e, b and q̈_T (:mod:`~drake_cable.control.tracking`);
3. avoidance: each function's q̈_a, weight and hard row; q̈_A = Σ w_i q̈_a,i;
4. further cost terms: the null-space damping / posture term when its weight is > 0
   (:mod:`~drake_cable.control.null_space`);
5. the QP in z = [q̈; a] (:mod:`~drake_cable.control.qp`), solved by a backend
   (:mod:`~drake_cable.control.solvers`).

Each step is one compiled call (:mod:`drake_cable.kernels`) on arrays the law allocates once;
what is left in Python is the order of the steps, the avoidance functions' results and the
solver call. A failed solve or a non-finite input is reported (status and reason), never raised.

The manipulability term needs cable-driven coordinates (K(q) is a property of their cable
Jacobian): on a robot with none (no cables, or every joint motor-driven, p = n) it is left out
and :attr:`ReactiveLaw.notes` says so; such a robot runs on its joint efforts alone.
"""

import math
import time
from dataclasses import dataclass

import numpy as np

from drake_cable.config.controller import ControllerSettings
from drake_cable.control.avoidance import combine
from drake_cable.control.diagnostics import (
    DIAGNOSTIC_INDEX,
    FAILED,
    GEOMETRY,
    NONFINITE,
    OK,
    STATUS_NAMES,
    new_diagnostics_list,
)
from drake_cable.control.interference import InterferenceAvoidance
from drake_cable.control.joint_limits import JointLimitAvoidance
from drake_cable.control.manipulability import ManipulabilityAvoidance
from drake_cable.control.null_space import NullSpaceDamping
from drake_cable.control.qp import ReactiveQP
from drake_cable.control.solvers import make_backend
from drake_cable.kernels.entry import compiled_entry
from drake_cable.kernels.qp import all_finite3
from drake_cable.kernels.tracking import PLAIN, POSE, SUBSET, track, tracking_data

__all__ = ["ReactiveLaw", "StepResult"]

_STATUS, _SOLVER_FLAG, _SOLVE_TIME, _TICK_TIME = (
    DIAGNOSTIC_INDEX[k] for k in ("status", "solver_flag", "solve_time", "tick_time")
)
_HARD_ROWS, _ITERATIONS, _EOM_RESIDUAL = (
    DIAGNOSTIC_INDEX[k] for k in ("hard_rows_active", "qp_iterations", "eom_residual")
)
_TRACKING_ERROR, _ORIENTATION_ERROR = (DIAGNOSTIC_INDEX[k] for k in ("tracking_error", "orientation_error"))


def _gains(values, r: int, name: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 1:
        arr = np.full(r, arr[0])
    if arr.shape != (r,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected 1 or {r} finite values, got {list(values)}")
    return arr


@dataclass(slots=True)
class StepResult:
    """One tick's outcome: actuation a (m+p), q̈ (n), status, reason, diagnostics vector."""

    a: np.ndarray
    qdd: np.ndarray
    status: int
    reason: str
    diagnostics: np.ndarray
    avoidance: list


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
        self.w_a = _gains(settings.w_a if settings.w_a is not None else [1.0], na, "w_a")
        self.a_min, self.a_max = robot.actuation_bounds()
        self.form = settings.avoidance_form
        self.avoidances = []
        if settings.interference.enabled:
            self.avoidances.append(
                InterferenceAvoidance(robot, settings.interference, self.period, self.form)
            )
        if settings.joint_limits.enabled:
            self.avoidances.append(JointLimitAvoidance(robot, settings.joint_limits, self.period, self.form))
        self.notes = []
        if settings.manipulability.enabled:  # last: its finite differences move the context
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
        # tick), so that the tracking kernel runs through its compiled entry point (no numba
        # dispatch per tick, see drake_cable.kernels.entry)
        self._reference = np.zeros(3 * r)
        self._d = np.zeros(robot.n)
        terms = self.terms
        self._rotation = self._no_rotation if terms.R is None else terms.R
        self._track = compiled_entry(
            track,
            self._tracking,
            terms.x,
            self._rotation,
            terms.J,
            terms.Jdot_v,
            terms.v,
            self._reference,
            self._d,
        )
        self._inputs_finite = compiled_entry(all_finite3, terms.q, terms.v, self._reference)
        self.qp.bind(B=terms.B, qdd_T=self._qdd_T)

    def step(
        self, q: np.ndarray, v: np.ndarray, reference: np.ndarray, theta: np.ndarray, t: float = 0.0
    ) -> StepResult:
        """Solve one tick. Returns a NaN actuation with a non-OK status on failure.

        ``q``, ``v``, ``reference`` and ``theta`` are float arrays; ``t`` [s] is the tick's time
        (only a null-space posture path depends on it). The returned arrays are new, the law's
        :attr:`terms` are overwritten by the next tick."""
        t0 = time.perf_counter()
        robot = self.robot
        diag = new_diagnostics_list()  # a list until the result is made (see new_diagnostics_list)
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
        if not self._inputs_finite(terms.q, terms.v, self._reference):
            return self._failed(NONFINITE, "non-finite state or reference", diag, t0, nz, [])
        n = robot.n
        self._d[:] = theta[:n]
        alpha = math.exp(theta[n])
        beta = math.exp(theta[n + 1])
        robot.update_tick_terms(terms, None, None)
        if not terms.cables_finite:
            self.last_failure = robot.geometry_problem(q) or "non-finite cable lengths or Jacobian"
            return self._failed(GEOMETRY, self.last_failure, diag, t0, nz, [])
        err_p, err_o = self._track(
            self._tracking, terms.x, self._rotation, terms.J, terms.Jdot_v, terms.v, self._reference, self._d
        )
        diag[_TRACKING_ERROR] = err_p
        diag[_ORIENTATION_ERROR] = err_o
        # With β = 0 the avoiding accelerations do not enter the cost: their gradients are only
        # needed for hard rows (each function decides), which saves the work.
        need_gradient = beta > 0.0
        results = [f.evaluate(terms, need_gradient) for f in self.avoidances]
        qp = self.qp
        k = 0
        for res in results:  # every term in the same form: its entries, its hard row
            for name, value in res.diagnostics.items():
                diag[DIAGNOSTIC_INDEX[name]] = value
            row = res.hard_row(self.period, v)
            if row is not None:
                qp.hard_A[k] = row[0]
                qp.hard_lower[k] = row[1]
                k += 1
        qp.n_active = k
        qdd_A = combine(results, n, self.form)
        costs = [term.evaluate(terms, t) for term in self.costs] if self.costs else ()
        diag[_HARD_ROWS] = k
        qp.update_bound(
            terms.M, terms.C, terms.G, qdd_A, alpha, beta, self.a_min, self.a_max, self.w_a, costs
        )
        sol = self.backend.solve(qp)
        diag[_SOLVER_FLAG] = sol.exit_flag
        diag[_SOLVE_TIME] = sol.solve_time
        diag[_ITERATIONS] = sol.iterations
        if sol.status != OK:
            return self._failed(sol.status, sol.reason, diag, t0, nz, results)
        finite, residual = qp.check_solution(sol.z)
        if not finite:
            return self._failed(FAILED, f"{self.backend.name}: non-finite solution", diag, t0, nz, results)
        diag[_EOM_RESIDUAL] = residual
        diag[_TICK_TIME] = time.perf_counter() - t0
        return StepResult(sol.z[n:], sol.z[:n], OK, "", np.array(diag, dtype=float), results)

    def describe(self, status: int, flag: float) -> str:
        """A failure's reason from its status code and the solver's exit flag."""
        if status == NONFINITE:
            return "non-finite state or reference"
        if status == GEOMETRY:
            return f"undefined cable geometry: {self.last_failure}"
        return (
            f"{STATUS_NAMES.get(int(status), 'unknown status')} ({self.backend.name} exit flag {int(flag)})"
        )

    def _failed(self, status, reason, diag, t0, nz, results) -> StepResult:
        diag[_STATUS] = status
        diag[_TICK_TIME] = time.perf_counter() - t0
        n = self.robot.n
        nan = np.full(nz, np.nan)
        return StepResult(nan[n:], nan[:n], status, reason, np.array(diag, dtype=float), results)
