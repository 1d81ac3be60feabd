"""The math of one reactive control tick (TCST 2023 §IV-V, Algorithm 2), free of the systems
framework so that it can be tested alone.

Given the state (q, q̇), the reference [x_d; ẋ_d; ẍ_d] and θ = [d_1..d_n, ln α, ln β]:

1. model terms at (q, q̇) from one context update (``CableRobot.tick_terms``);
2. tracking: e, b and q̈_T (:mod:`~drake_cable.control.tracking`);
3. avoidance: each function's q̈_a, weight and hard row; q̈_A = Σ w_i q̈_a,i;
4. the QP in z = [q̈; a] (:mod:`~drake_cable.control.qp`), solved by a backend
   (:mod:`~drake_cable.control.solvers`).

A failed solve or a non-finite input is reported (status and reason), never raised.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from drake_cable.control.avoidance import AVOIDANCE_FORMS, combine
from drake_cable.control.interference import InterferenceAvoidance, InterferenceSettings
from drake_cable.control.joint_limits import JointLimitAvoidance, JointLimitSettings
from drake_cable.control.manipulability import ManipulabilityAvoidance, ManipulabilitySettings
from drake_cable.control.qp import ReactiveQP
from drake_cable.control.solvers import FAILED, OK, STATUS_NAMES, make_backend
from drake_cable.control.tracking import commanded_acceleration, tracking_target

NONFINITE = 3
STATUS = dict(STATUS_NAMES)
STATUS[NONFINITE] = "non-finite input"

#: Names of the entries of the diagnostics vector, in order.
DIAGNOSTICS = (
    "status",  # 0 ok, 1 infeasible QP, 2 solver failure, 3 non-finite input
    "solver_flag",  # the backend's raw exit flag
    "solve_time",  # s, QP solve alone (wall clock)
    "tick_time",  # s, the whole tick (wall clock)
    "manipulability",  # K(q) (NaN if the term is off)
    "delta_min",  # m, smallest cable-link distance (NaN if off)
    "interference_weight",  # w(q) of the interference term (0 if off)
    "joint_limit_margin",  # worst margin to a joint limit (NaN if off)
    "hard_rows_active",  # number of hard rows imposed
    "qp_iterations",
    "eom_residual",  # max |M q̈ + C + G − B a| of the solution
    "tracking_error",  # m, ‖e‖ of the position part
    "orientation_error",  # rad, ‖e_o‖ of the rotation-vector part (NaN for position spaces)
)
DIAG = {name: i for i, name in enumerate(DIAGNOSTICS)}
#: Diagnostics that are wall-clock timings (excluded when comparing runs for determinism).
TIMING_DIAGNOSTICS = ("solve_time", "tick_time")


@dataclass
class ControllerSettings:
    """Settings of the reactive controller (TCST 2023 Table III gives rate, K_p, K_d, α, β).

    Attributes:
        rate_hz: control rate (100 or 200 in the paper); T_s = 1/rate_hz.
        kp, kd: diagonal PD gains, one per operational coordinate or one for all of them.
        kp_orientation, kd_orientation: for a space with orientation rows, their gains
            (one value, or one per orientation row; override those entries of kp, kd).
        w_q: diagonal of the joint weight W_q of the weighted pseudo-inverse (default ones).
        w_a: diagonal of the actuation weight W_a (default ones).
        solver: QP backend (daqp, clarabel, osqp, proxsuite).
        avoidance_form: ``paper`` (q̈_a = (k₁∇hᵀ − q̇)/T_s, q̈_A = Σ w_i q̈_a,i) or ``caspr``
            (k₁(∇hᵀ − q̇)/T_s, the sum divided by n), see :mod:`drake_cable.control.avoidance`.
        manipulability, interference, joint_limits: the avoidance functions.
    """

    rate_hz: float = 100.0
    kp: list[float] = field(default_factory=lambda: [200.0])
    kd: list[float] = field(default_factory=lambda: [28.0])
    kp_orientation: list[float] | None = None
    kd_orientation: list[float] | None = None
    w_q: list[float] | None = None
    w_a: list[float] | None = None
    solver: str = "daqp"
    avoidance_form: str = "paper"
    manipulability: ManipulabilitySettings = field(default_factory=ManipulabilitySettings)
    interference: InterferenceSettings = field(default_factory=InterferenceSettings)
    joint_limits: JointLimitSettings = field(default_factory=JointLimitSettings)


def theta_vector(d, alpha: float, beta: float) -> np.ndarray:
    """θ = [d_1..d_n, ln α, ln β] (β = 0 gives ln β = −∞)."""
    with np.errstate(divide="ignore"):
        return np.concatenate([np.asarray(d, dtype=float), [math.log(alpha)], [np.log(beta)]])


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
    """The reactive controller's tick, for one robot and one settings object."""

    def __init__(self, robot, settings: ControllerSettings):
        self.robot = robot
        self.settings = settings
        if not settings.rate_hz > 0:
            raise ValueError(f"rate_hz must be positive, got {settings.rate_hz}")
        self.period = 1.0 / settings.rate_hz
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
        if np.any(self.w_inv <= 0) or np.any(self.w_a <= 0):
            raise ValueError("w_q and w_a must be positive")
        self.a_min, self.a_max = robot.actuation_bounds()
        if settings.avoidance_form not in AVOIDANCE_FORMS:
            raise ValueError(
                f"avoidance_form must be one of {', '.join(AVOIDANCE_FORMS)}, got {settings.avoidance_form!r}"
            )
        self.form = settings.avoidance_form
        self.avoidances = []
        if settings.interference.enabled:
            self.avoidances.append(
                InterferenceAvoidance(robot, settings.interference, self.period, self.form)
            )
        if settings.joint_limits.enabled:
            self.avoidances.append(JointLimitAvoidance(robot, settings.joint_limits, self.period, self.form))
        if settings.manipulability.enabled:  # last: its finite differences move the context
            self.avoidances.append(
                ManipulabilityAvoidance(robot, settings.manipulability, self.period, self.form)
            )
        self._needs_links = settings.interference.enabled
        self.qp = ReactiveQP(robot.n, na, len(self.avoidances))
        self.backend = make_backend(settings.solver)
        self.n_theta = robot.n + 2

    def step(self, q: np.ndarray, v: np.ndarray, reference: np.ndarray, theta: np.ndarray) -> StepResult:
        """Solve one tick. Returns a NaN actuation with a non-OK status on failure."""
        t0 = time.perf_counter()
        robot = self.robot
        diag = np.zeros(len(DIAGNOSTICS))
        diag[DIAG["manipulability"]] = np.nan
        diag[DIAG["delta_min"]] = np.nan
        diag[DIAG["joint_limit_margin"]] = np.nan
        diag[DIAG["orientation_error"]] = np.nan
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
        diag[DIAG["tracking_error"]] = float(np.sqrt(ep @ ep))
        if self._orientation_rows is not None:
            eo = e[self._orientation_rows]
            diag[DIAG["orientation_error"]] = float(np.sqrt(eo @ eo))
        qdd_T = tracking_target(terms.J, b, self.w_inv, d)
        # With β = 0 the avoiding accelerations do not enter the cost: their gradients are only
        # needed for hard rows (each function decides), which saves the finite differences.
        results = [f.evaluate(terms, need_gradient=beta > 0.0) for f in self.avoidances]
        hard_rows = []
        for res in results:
            if res.name == "manipulability":
                diag[DIAG["manipulability"]] = res.h
            elif res.name == "interference":
                diag[DIAG["delta_min"]] = res.h
                diag[DIAG["interference_weight"]] = res.weight
            elif res.name == "joint_limits":
                diag[DIAG["joint_limit_margin"]] = res.h
            if res.hard_active and np.any(res.gradient):
                # ∇h (q̇ + T_s q̈) ≥ ε  ⇔  T_s ∇h q̈ ≥ ε − ∇h q̇
                hard_rows.append((self.period * res.gradient, res.epsilon - res.gradient @ v))
        qdd_A = combine(results, n, self.form)
        diag[DIAG["hard_rows_active"]] = len(hard_rows)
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
        )
        sol = self.backend.solve(self.qp)
        diag[DIAG["solver_flag"]] = sol.exit_flag
        diag[DIAG["solve_time"]] = sol.solve_time
        diag[DIAG["qp_iterations"]] = sol.iterations
        if sol.status != OK:
            return self._failed(sol.status, sol.reason, diag, t0, nz, results)
        if not np.all(np.isfinite(sol.z)):
            return self._failed(FAILED, f"{self.backend.name}: non-finite solution", diag, t0, nz, results)
        diag[DIAG["eom_residual"]] = self.qp.eom_residual(sol.z)
        diag[DIAG["tick_time"]] = time.perf_counter() - t0
        return StepResult(sol.z[n:], sol.z[:n], OK, "", diag, results)

    def describe(self, status: int, flag: float) -> str:
        """A failure's reason from its status code and the solver's exit flag."""
        if status == NONFINITE:
            return "non-finite state or reference"
        return f"{STATUS.get(int(status), 'unknown status')} ({self.backend.name} exit flag {int(flag)})"

    def _failed(self, status, reason, diag, t0, nz, results) -> StepResult:
        diag[DIAG["status"]] = status
        diag[DIAG["tick_time"]] = time.perf_counter() - t0
        n = self.robot.n
        nan = np.full(nz, np.nan)
        return StepResult(nan[n:], nan[:n], status, reason, diag, results)
