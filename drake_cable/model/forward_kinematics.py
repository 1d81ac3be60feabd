"""Forward kinematics (FK): the joint configuration q from measured cable lengths.

The cable lengths l = s1(q) observe only the coordinates they depend on; the directly actuated
joints either do not move any cable (zero columns of L) or would make the problem square or
underdetermined, so they come from joint encoders. :class:`ForwardKinematics` splits q into

* the ``unknown`` coordinates u (default: ``robot.cable_driven_coordinates``), solved from
  the lengths, and
* the ``known`` coordinates k (the complement, increasing index order), taken from encoders,

and solves the nonlinear least-squares problem

    min over q_u   ½‖l(q_u, q_k) − l_meas‖²

by a Levenberg–Marquardt iteration (damped Gauss–Newton): with r = l(q) − l_meas and
L_u = ∂l/∂q_u, the step solves (L_uᵀL_u + μI) Δ = −L_uᵀr; a step is accepted when it lowers the
cost (up to the cost's roundoff, ≈ 2‖r‖·16ε·max|l|: below that, changes of the cost are noise
while the gradient is still computed accurately), and μ (tiny by default, so accepted steps
are Gauss–Newton steps with quadratic convergence for consistent lengths) grows on
rejections. The iteration stops when the step is below 1e-14·(1 + ‖q‖), when a step makes
no measurable progress and the gradient is already small (or after 3 such steps), after 8
consecutive rejections, or at ``max_iterations``. With m > |u| noisy lengths are
inconsistent, so the residual at the solution is not zero; *converged* therefore means that
the normal-equation gradient ‖L_uᵀr‖ vanishes (to ``tolerance``·(1 + ‖l_meas‖)), i.e. q is a
stationary point of the least-squares cost, **or** that the decrease a full Gauss-Newton step
would still bring, gᵀ(L_uᵀL_u)⁻¹g, is below ``cost_tolerance``·cost. The second test matters
with noisy lengths near an ill-conditioned L_u, where the iteration converges only linearly:
with cost ≈ (m − k)σ² it bounds the remaining optimisation error to √(cost_tolerance·(m − k))
of the noise-induced uncertainty along every direction (1.4 % for 1e-4 and m − k = 2), so the
estimate is as good as the data allow. With consistent lengths the predicted decrease equals
the cost until the end, so there only the gradient test applies.

The solver never raises for numerical trouble (non-finite lengths, undefined geometry,
singular normal equations): it returns ``converged=False`` with a ``reason`` and the best
estimate found (the warm start with the encoder values if nothing better).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_STEP_TOLERANCE = 1e-14  # stop when ‖Δ‖ < this·(1 + ‖q‖)
_STALL = 1e-15  # an accepted step lowering the cost by less than this·cost made no progress
_MAX_STALLS = 3  # consecutive steps without progress before giving up (cost stall)
_MAX_REJECTIONS = 8  # consecutive rejected steps before giving up
_ROUNDOFF = 16.0 * np.finfo(float).eps  # relative accuracy of one cable-length evaluation


@dataclass
class FKResult:
    """One forward-kinematics solve.

    Attributes:
        q: (n,) configuration, model order (the best estimate even when not converged).
        residual: ‖l(q) − l_meas‖₂ [m] at ``q`` (NaN if undefined).
        iterations: number of Levenberg–Marquardt steps tried.
        converged: the normal-equation gradient ‖L_uᵀ r‖ is below the tolerance.
        reason: "" if converged, else why not.
    """

    q: np.ndarray
    residual: float
    iterations: int
    converged: bool
    reason: str


class ForwardKinematics:
    """Solve the unknown coordinates from cable lengths (see the module docstring).

    Args:
        robot: the :class:`~drake_cable.model.robot.CableRobot`.
        unknown: indices (model order) of the coordinates solved from the lengths; default
            ``robot.cable_driven_coordinates``. All others come from encoders.
        max_iterations: bound on the Levenberg–Marquardt steps per solve.
        tolerance: convergence threshold on ‖L_uᵀ r‖ / (1 + ‖l_meas‖) [m].
        damping: initial (and minimum) Levenberg–Marquardt damping, relative to the largest
            diagonal entry of L_uᵀL_u.
        cost_tolerance: converged also when a full Gauss-Newton step would lower the cost by
            less than this fraction (see the module docstring).

    Raises:
        ValueError: if ``unknown`` holds invalid or repeated indices, or if the lengths do not
            determine the unknown coordinates at ``robot.q_initial`` (L restricted to them
            lacks full column rank); the message names the coordinates.

    Uses ``robot.cable_lengths`` and ``robot.cable_jacobian_fast``, i.e. the robot's private
    context.
    """

    def __init__(
        self,
        robot,
        *,
        unknown=None,
        max_iterations: int = 20,
        tolerance: float = 1e-12,
        damping=1e-9,
        cost_tolerance: float = 1e-4,
    ):
        self.robot = robot
        n = robot.n
        if unknown is None:
            unknown = robot.cable_driven_coordinates
        u = np.asarray(unknown, dtype=int).reshape(-1)
        if u.size and (u.min() < 0 or u.max() >= n):
            raise ValueError(
                f"{robot.name}: unknown coordinate indices must lie in [0, {n}), got {u.tolist()}"
            )
        if len(np.unique(u)) != len(u):
            raise ValueError(f"{robot.name}: repeated unknown coordinate indices {u.tolist()}")
        self.unknown = np.sort(u)
        self.known = np.setdiff1d(np.arange(n), self.unknown)
        if max_iterations < 0:
            raise ValueError(f"max_iterations must be >= 0, got {max_iterations}")
        if not tolerance > 0.0 or not damping >= 0.0:
            raise ValueError(f"need tolerance > 0 and damping >= 0, got {tolerance}, {damping}")
        if not 0.0 <= cost_tolerance < 1.0:
            raise ValueError(f"cost_tolerance must lie in [0, 1), got {cost_tolerance}")
        self.cost_tolerance = float(cost_tolerance)
        self.max_iterations = int(max_iterations)
        self.tolerance = float(tolerance)
        self.damping = float(damping)
        self._check_rank()

    @property
    def unknown_names(self) -> list[str]:
        return [self.robot.coordinate_names[i] for i in self.unknown]

    @property
    def known_names(self) -> list[str]:
        return [self.robot.coordinate_names[i] for i in self.known]

    def _check_rank(self) -> None:
        robot = self.robot
        k = len(self.unknown)
        if k == 0:
            return
        names = self.unknown_names
        if k > robot.m:
            raise ValueError(
                f"{robot.name}: {robot.m} cable lengths cannot determine the {k} coordinates {names}"
            )
        Lu = robot.cable_jacobian(robot.q_initial)[:, self.unknown]
        col_norm = np.linalg.norm(Lu, axis=0)
        scale = max(float(col_norm.max()), 1e-300)
        zero = col_norm <= 1e-10 * scale
        if zero.any():
            bad = [nm for nm, z in zip(names, zero) if z]
            raise ValueError(
                f"{robot.name}: the cable lengths do not depend on the coordinates {bad} at q_initial "
                f"(zero columns of L); take them from encoders (exclude them from `unknown`)"
            )
        _, s, vt = np.linalg.svd(Lu)
        if s[-1] <= 1e-8 * s[0]:
            null = np.abs(vt[-1])
            bad = [nm for nm, c in zip(names, null) if c > 0.1 * null.max()]
            raise ValueError(
                f"{robot.name}: L restricted to the unknown coordinates {names} is rank deficient at "
                f"q_initial (singular values {np.array2string(s, precision=3)}); the lengths cannot "
                f"separate the coordinates {bad}"
            )

    def solve(self, lengths, q_guess, encoders=None) -> FKResult:
        """Configuration matching the measured cable ``lengths`` (m,) [m].

        Args:
            lengths: (m,) measured cable lengths [m].
            q_guess: (n,) warm start, model order (its unknown coordinates start the iteration).
            encoders: values of the known coordinates (``self.known`` order), or None to take
                them from ``q_guess``.
        """
        robot = self.robot
        u = self.unknown
        l_meas = np.asarray(lengths, dtype=float).reshape(-1)
        if l_meas.shape != (robot.m,):
            raise ValueError(f"{robot.name}: lengths must have shape ({robot.m},), got {l_meas.shape}")
        q = np.array(q_guess, dtype=float).reshape(-1)
        if q.shape != (robot.n,):
            raise ValueError(f"{robot.name}: q_guess must have shape ({robot.n},), got {q.shape}")
        if encoders is not None:
            enc = np.asarray(encoders, dtype=float).reshape(-1)
            if enc.shape != (len(self.known),):
                raise ValueError(
                    f"{robot.name}: encoders must have shape ({len(self.known)},) (coordinates "
                    f"{self.known_names}), got {enc.shape}"
                )
            q[self.known] = enc
        if not np.all(np.isfinite(l_meas)):
            return FKResult(q, float("nan"), 0, False, "non-finite cable lengths")
        if not np.all(np.isfinite(q)):
            return FKResult(q, float("nan"), 0, False, "non-finite warm start or encoder values")
        r = robot.cable_lengths(q) - l_meas
        cost = float(r @ r)
        if not np.isfinite(cost):
            return FKResult(q, float("nan"), 0, False, "cable geometry undefined at the warm start")
        if len(u) == 0:
            return FKResult(q, np.sqrt(cost), 0, True, "")
        tol_g = self.tolerance * (1.0 + float(np.sqrt(l_meas @ l_meas)))
        # Resolution of one residual evaluation, and of the cost near the current residual:
        # cost changes below it are roundoff, so they neither reject a step nor count as progress.
        eps_r = _ROUNDOFF * (1.0 + float(np.max(np.abs(l_meas))))
        Lu = robot.cable_jacobian_fast(q)[:, u]
        if not np.all(np.isfinite(Lu)):
            return FKResult(q, np.sqrt(cost), 0, False, "cable Jacobian undefined at the warm start")
        g = Lu.T @ r
        H = Lu.T @ Lu
        h_max = max(float(np.max(np.diag(H))), 1e-300)
        mu_min = self.damping * h_max
        mu = mu_min
        eye = np.eye(len(u))
        iterations = 0
        rejections = 0
        stalls = 0
        stop = "maximum iterations reached"
        while iterations < self.max_iterations:
            iterations += 1
            try:
                step = np.linalg.solve(H + mu * eye, -g)
            except np.linalg.LinAlgError:
                step = None
            if step is None or not np.all(np.isfinite(step)):
                if mu >= 1e6 * h_max:
                    stop = "singular normal equations"
                    break
                mu = max(10.0 * mu, 1e-6 * h_max)
                continue
            if np.sqrt(step @ step) < _STEP_TOLERANCE * (1.0 + np.sqrt(q @ q)):
                stop = "step below tolerance"
                break
            q_trial = q.copy()
            q_trial[u] += step
            r_trial = robot.cable_lengths(q_trial) - l_meas
            cost_trial = float(r_trial @ r_trial)
            slack = 2.0 * eps_r * (np.sqrt(cost) + eps_r)
            if cost_trial < cost + slack:  # NaN compares False: undefined geometry is a rejection
                Lu_trial = robot.cable_jacobian_fast(q_trial)[:, u]
                if not np.all(np.isfinite(Lu_trial)):
                    stop = "cable Jacobian undefined"
                    break
                decrease = cost - cost_trial
                q, r, cost, Lu = q_trial, r_trial, cost_trial, Lu_trial
                g = Lu.T @ r
                H = Lu.T @ Lu
                mu = max(mu / 3.0, mu_min)
                rejections = 0
                if decrease <= max(_STALL * cost, slack):  # no measurable progress
                    stalls += 1
                    if stalls >= _MAX_STALLS or float(np.sqrt(g @ g)) <= tol_g:
                        stop = "cost decrease stalled"
                        break
                else:
                    stalls = 0
            else:
                rejections += 1
                if rejections >= _MAX_REJECTIONS:
                    stop = "cost decrease stalled (steps rejected)"
                    break
                mu = max(10.0 * mu, 1e-4 * h_max)
        g_norm = float(np.sqrt(g @ g))
        converged = bool(g_norm <= tol_g)
        if not converged and cost > 0.0:
            converged = self._gauss_newton_decrease(g, H, mu_min) <= self.cost_tolerance * cost
        reason = "" if converged else f"{stop}; gradient ‖L_uᵀr‖ = {g_norm:.3g} > {tol_g:.3g}"
        return FKResult(q, float(np.sqrt(cost)), iterations, converged, reason)

    @staticmethod
    def _gauss_newton_decrease(g: np.ndarray, H: np.ndarray, mu: float) -> float:
        """gᵀ(H + μI)⁻¹g: the cost decrease a full (minimally damped) Gauss-Newton step predicts
        (+inf when the normal equations cannot be solved)."""
        try:
            step = np.linalg.solve(H + mu * np.eye(len(g)), g)
        except np.linalg.LinAlgError:
            return float("inf")
        decrease = float(g @ step)
        return decrease if np.isfinite(decrease) else float("inf")
