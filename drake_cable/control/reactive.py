"""The math of one reactive control tick (TCST 2023 §IV-V, Algorithm 2), free of the systems
framework so that it can be tested alone.

Given the state (q, q̇), the reference [x_d; ẋ_d; ẍ_d] and θ = [d_1..d_n, ln α, ln β]:

1. model terms at (q, q̇) from one context update (``CableRobot.tick_terms``);
2. tracking: e, b and q̈_T (:mod:`~drake_cable.control.tracking`);
3. avoidance: each function's q̈_a, weight and hard row; q̈_A = Σ w_i q̈_a,i;
4. further cost terms: the null-space damping / posture term when its weight is > 0
   (:mod:`~drake_cable.control.null_space`);
5. the QP in z = [q̈; a] (:mod:`~drake_cable.control.qp`), solved by a backend
   (:mod:`~drake_cable.control.solvers`).

A failed solve or a non-finite input is reported (status and reason), never raised.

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
from drake_cable.control.diagnostics import FAILED, FIELD, NONFINITE, OK, STATUS_NAMES, new_diagnostics
from drake_cable.control.interference import InterferenceAvoidance
from drake_cable.control.joint_limits import JointLimitAvoidance
from drake_cable.control.manipulability import ManipulabilityAvoidance
from drake_cable.control.null_space import NullSpaceDamping
from drake_cable.control.qp import ReactiveQP
from drake_cable.control.solvers import make_backend
from drake_cable.control.tracking import commanded_acceleration, tracking_target

__all__ = ["ReactiveLaw", "StepResult"]


def _gains(values, r: int, name: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 1:
        arr = np.full(r, arr[0])
    if arr.shape != (r,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected 1 or {r} finite values, got {list(values)}")
    return arr


@dataclass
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
        self.orientation = True if space.is_pose else (space.orientation_rows, space.orientation_axes)
        self._position_rows = space.position_rows
        self._orientation_rows = space.orientation_rows if space.has_orientation else None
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

    def step(self, q: np.ndarray, v: np.ndarray, reference: np.ndarray, theta: np.ndarray) -> StepResult:
        """Solve one tick. Returns a NaN actuation with a non-OK status on failure."""
        t0 = time.perf_counter()
        robot = self.robot
        diag = new_diagnostics()
        nz = robot.n + robot.m + robot.p
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and np.all(np.isfinite(reference))):
            return self._failed(NONFINITE, "non-finite state or reference", diag, t0, nz, [])
        n = robot.n
        d = theta[:n]
        alpha = math.exp(theta[n])
        beta = math.exp(theta[n + 1])
        terms = robot.tick_terms(q, v, link_segments=self._needs_links)
        b, e = commanded_acceleration(terms, reference, self.kp, self.kd, self.orientation)
        ep = e[self._position_rows]
        diag[FIELD.tracking_error] = float(np.sqrt(ep @ ep))
        if self._orientation_rows is not None:
            eo = e[self._orientation_rows]
            diag[FIELD.orientation_error] = float(np.sqrt(eo @ eo))
        qdd_T = tracking_target(terms.J, b, self.w_inv, d, self.pinv_damping)
        # With β = 0 the avoiding accelerations do not enter the cost: their gradients are only
        # needed for hard rows (each function decides), which saves the finite differences.
        results = [f.evaluate(terms, need_gradient=beta > 0.0) for f in self.avoidances]
        hard_rows = []
        for res in results:  # every term in the same form: its entries, its hard row
            for name, value in res.diagnostics.items():
                diag[getattr(FIELD, name)] = value
            row = res.hard_row(self.period, v)
            if row is not None:
                hard_rows.append(row)
        qdd_A = combine(results, n, self.form)
        costs = [term.evaluate(terms) for term in self.costs]
        diag[FIELD.hard_rows_active] = len(hard_rows)
        self.qp.update(
            M=terms.M,
            B=terms.B,
            C=terms.C,
            G=terms.G,
            a_min=self.a_min,
            a_max=self.a_max,
            qdd_T=qdd_T,
            qdd_A=qdd_A,
            alpha=alpha,
            beta=beta,
            W_a=self.w_a,
            hard_rows=hard_rows,
            costs=costs,
        )
        sol = self.backend.solve(self.qp)
        diag[FIELD.solver_flag] = sol.exit_flag
        diag[FIELD.solve_time] = sol.solve_time
        diag[FIELD.qp_iterations] = sol.iterations
        if sol.status != OK:
            return self._failed(sol.status, sol.reason, diag, t0, nz, results)
        if not np.all(np.isfinite(sol.z)):
            return self._failed(FAILED, f"{self.backend.name}: non-finite solution", diag, t0, nz, results)
        diag[FIELD.eom_residual] = self.qp.eom_residual(sol.z)
        diag[FIELD.tick_time] = time.perf_counter() - t0
        return StepResult(sol.z[n:], sol.z[:n], OK, "", diag, results)

    def describe(self, status: int, flag: float) -> str:
        """A failure's reason from its status code and the solver's exit flag."""
        if status == NONFINITE:
            return "non-finite state or reference"
        return (
            f"{STATUS_NAMES.get(int(status), 'unknown status')} ({self.backend.name} exit flag {int(flag)})"
        )

    def _failed(self, status, reason, diag, t0, nz, results) -> StepResult:
        diag[FIELD.status] = status
        diag[FIELD.tick_time] = time.perf_counter() - t0
        n = self.robot.n
        nan = np.full(nz, np.nan)
        return StepResult(nan[n:], nan[:n], status, reason, diag, results)
