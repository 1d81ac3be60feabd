"""A held joint path along a trajectory: the self-motion chosen so that tensions within their
bounds hold every pose of it at rest (ours; the paper plans no joint path).

A redundant robot can follow its operational trajectory with many joint paths. The controller's
null-space term keeps a posture (by default the start pose); on a robot whose start lies near
the edge of what its cables can hold, the path that keeps the start's posture may leave the
held set although others stay well inside it (CASPR's test_MCDM: a 4 mm helix leaves it after
3.5 s with the start's posture, while twisting the chain by 0.8 rad holds every pose with
tensions at least 85 N from their bounds). This module finds such a path, sample by sample:

    max_{q, a, t}  t   subject to   B(q) a = G(q),   a_min + t ≤ a ≤ a_max − t,
                                    e(q, x_d(t_k)) = 0,   ‖q − q_{k−1}‖ ≤ ρ,   q_min ≤ q ≤ q_max,

the static tension margin t [N or N·m] (:func:`tension_margin`: how far the best holding
actuation stays from its bounds) made as large as the step ρ [rad or m] from the previous
sample's pose allows, e the tracking error of the operational space's tracked rows
(:func:`~drake_cable.control.tracking.tracking_error`). Solved by SciPy's SLSQP from the
previous sample's solution; each sample's pose is accepted only when, checked independently,
it reaches x_d within the tolerance and :func:`~drake_cable.model.statics.holding_actuation`
holds it. The result is the rows [t, q] of a posture path
(``controller.null_space.posture_path``) that the controller's null-space term then follows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog, minimize

from drake_cable.control.tracking import tracking_error
from drake_cable.errors import CableGeometryError
from drake_cable.model.robot import CableRobot
from drake_cable.model.statics import holding_actuation

__all__ = ["MARGIN_CAP", "HeldPath", "plan_held_path", "tension_margin"]

#: The margin reported where no finite bound limits it [N or N·m].
MARGIN_CAP = 1e9
#: Forward-difference step in q [rad or m] of the constraints' Jacobians.
_FD_STEP = 1e-7


@dataclass
class HeldPath:
    """A planned held path.

    Attributes:
        times: (k,) sample times [s], the first 0. postures: (k, n) poses, model order.
        margins: (k,) static tension margins [N or N·m] (:func:`tension_margin`).
        stop: the first sample time the planner could not reach and hold, None if none.
        reason: why it stopped ("" if it did not).
    """

    times: np.ndarray
    postures: np.ndarray
    margins: np.ndarray
    stop: float | None
    reason: str

    def rows(self, digits: int = 6) -> list[list[float]]:
        """The path as ``posture_path`` rows [t, q_1, …, q_n], ``digits`` significant digits."""
        return [[float(f"{v:.{digits}g}") for v in (t, *q)] for t, q in zip(self.times, self.postures)]


def tension_margin(robot: CableRobot, q) -> float:
    """The static tension margin at q [N or N·m]: the largest t such that some actuation with
    a_min + t ≤ a ≤ a_max − t (the finite bounds only) holds q at rest (B(q) a = G(q));
    negative where none within the bounds does, −inf where none at all does or a cable's geometry
    is undefined at q, ``MARGIN_CAP`` where no bound limits it. A linear program (HiGHS)."""
    try:
        B = robot.actuation_matrix(q)
    except CableGeometryError:
        return -np.inf
    G = robot.gravity(q)
    a_min, a_max = robot.actuation_bounds()
    m = B.shape[1]
    low, high = np.isfinite(a_min), np.isfinite(a_max)
    cost = np.zeros(m + 1)
    cost[-1] = -1.0
    eye = np.eye(m)
    rows = np.vstack(
        [np.hstack([-eye[low], np.ones((low.sum(), 1))]), np.hstack([eye[high], np.ones((high.sum(), 1))])]
    )
    result = linprog(
        cost,
        A_ub=rows,
        b_ub=np.concatenate([-a_min[low], a_max[high]]),
        A_eq=np.hstack([B, np.zeros((B.shape[0], 1))]),
        b_eq=G,
        bounds=[(None, None)] * m + [(None, MARGIN_CAP)],
        method="highs",
    )
    return float(-result.fun) if result.status == 0 else -np.inf


def plan_held_path(
    robot: CableRobot, trajectory, tolerance: float, samples: int = 40, step: float = 0.1
) -> HeldPath:
    """The held path along ``trajectory`` (from the robot's q_initial) at ``samples`` + 1 equally
    spaced times, each pose within ``step`` (ρ [rad or m], Euclidean over q) of the previous and
    reaching the reference within ``tolerance`` [m] (module docstring). Stops at the first
    sample it cannot reach and hold; the rows up to there are kept."""
    n = robot.n
    q0 = np.asarray(robot.q_initial, dtype=float)
    a_min, a_max = robot.actuation_bounds()
    m = len(a_min)
    orientation = robot.operational_space.tracking_orientation
    rows = robot.operational_space.position_rows
    a0 = holding_actuation(robot, q0)
    if a0 is None:
        return HeldPath(
            np.zeros(1), q0[None], np.array([tension_margin(robot, q0)]), 0.0, "no tensions hold q_initial"
        )
    scale = max(float(np.max(np.abs(robot.gravity(q0)))), 1e-9)  # the EoM rows made O(1)
    lower = np.concatenate([robot.q_min, a_min, [-np.inf]])
    upper = np.concatenate([robot.q_max, a_max, [MARGIN_CAP]])
    bounds = [
        (lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None) for lo, hi in zip(lower, upper)
    ]
    z = np.concatenate([q0, a0, [tension_margin(robot, q0)]])
    times, postures, margins = [0.0], [q0.copy()], [z[-1]]

    def holding(z):
        return (robot.actuation_matrix(z[:n]) @ z[n : n + m] - robot.gravity(z[:n])) / scale

    def holding_jacobian(z):
        q, a = z[:n], z[n : n + m]
        B = robot.actuation_matrix(q)
        base = B @ a - robot.gravity(q)
        out = np.zeros((n, n + m + 1))
        for i in range(n):  # forward differences in q; exact in a
            dq = q.copy()
            dq[i] += _FD_STEP
            out[:, i] = (robot.actuation_matrix(dq) @ a - robot.gravity(dq) - base) / _FD_STEP
        out[:, n : n + m] = B
        return out / scale

    low, high = np.isfinite(a_min), np.isfinite(a_max)  # only finite bounds give margin rows
    eye = np.eye(m)
    bounds_jacobian = np.zeros((int(low.sum() + high.sum()), n + m + 1))
    bounds_jacobian[:, n : n + m] = np.vstack([eye[low], -eye[high]])
    bounds_jacobian[:, -1] = -1.0

    def within_bounds(z):
        a, t = z[n : n + m], z[-1]
        return np.concatenate([a[low] - a_min[low] - t, a_max[high] - t - a[high]])

    objective_gradient = np.zeros(n + m + 1)
    objective_gradient[-1] = -1.0

    for t in np.linspace(0.0, trajectory.duration, samples + 1)[1:]:
        x_d = trajectory.evaluate(float(t))[0]
        q_prev = postures[-1]

        def reaching(z, x_d=x_d):
            x, R = robot.operational_frame(z[:n])
            return tracking_error(x, R, x_d, orientation) / tolerance

        def reaching_jacobian(z, reaching=reaching):
            base = reaching(z)
            out = np.zeros((len(base), n + m + 1))
            for i in range(n):
                dz = z.copy()
                dz[i] += _FD_STEP
                out[:, i] = (reaching(dz) - base) / _FD_STEP
            return out

        def near(z, q_prev=q_prev):
            return step * step - float(np.sum((z[:n] - q_prev) ** 2))

        def near_gradient(z, q_prev=q_prev):
            out = np.zeros(n + m + 1)
            out[:n] = -2.0 * (z[:n] - q_prev)
            return out

        constraints = [
            {"type": "eq", "fun": holding, "jac": holding_jacobian},
            {"type": "eq", "fun": reaching, "jac": reaching_jacobian},
            {"type": "ineq", "fun": near, "jac": near_gradient},
        ]
        if len(bounds_jacobian):
            constraints.append({"type": "ineq", "fun": within_bounds, "jac": lambda z: bounds_jacobian})
        try:
            result = minimize(
                lambda z: -z[-1], z, jac=lambda z: objective_gradient, method="SLSQP", bounds=bounds,
                constraints=constraints,
                options={"maxiter": 200, "ftol": 1e-9},
            )  # fmt: skip
        except CableGeometryError as exc:  # the optimiser stepped where a cable is undefined
            return HeldPath(np.array(times), np.array(postures), np.array(margins), float(t), str(exc))
        q = result.x[:n]
        x, R = robot.operational_frame(q)
        miss = float(np.linalg.norm(tracking_error(x, R, x_d, orientation)[rows]))
        reason = ""
        if not np.all(np.isfinite(result.x)):
            reason = "the optimiser returned non-finite values"
        elif miss > tolerance:
            reason = f"the reference is not reached (miss {miss:.3g} m > {tolerance:.3g} m)"
        elif np.linalg.norm(q - q_prev) > step * (1.0 + 1e-6) + 1e-12:
            reason = "no pose within the step reaches the reference"
        elif holding_actuation(robot, q) is None:
            reason = "no pose within the step that reaches the reference is held by tensions within bounds"
        if reason:
            return HeldPath(np.array(times), np.array(postures), np.array(margins), float(t), reason)
        z = result.x
        times.append(float(t))
        postures.append(q.copy())
        margins.append(tension_margin(robot, q))
    return HeldPath(np.array(times), np.array(postures), np.array(margins), None, "")
