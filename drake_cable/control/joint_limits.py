"""Avoidance of joint limits, in margin form.

The paper's h = ½(q − q_max)² beyond the limits, 0 inside, grows *past* the limit, so
"increasing h" would push further out; like CASPR we use the signed worst-case margin

    h(q) = min_j min(q_max,j − q_j, q_j − q_min,j)

over the coordinates with finite limits, whose gradient is −e_j (upper limit) or +e_j (lower
limit) for the worst coordinate j. Its weight is the sigmoid w = 1/(1 + exp(λ (h − buffer))),
so the term fades in as a joint comes within ``buffer`` of a limit.
"""

import numpy as np

from drake_cable.config.controller import JointLimitSettings
from drake_cable.control.avoidance import AvoidanceResult, hard_row_active, sigmoid_weight
from drake_cable.kernels import avoidance as kernels
from drake_cable.kernels.entry import WorkspaceEntry


class JointLimitAvoidance:
    """h(q) = the worst margin to the joint limits; see the module docstring."""

    name = "joint_limits"

    def __init__(self, robot, settings: JointLimitSettings, period: float, form: str = "paper"):
        self.form = form  # "paper" or "caspr" (see drake_cable.control.avoidance)
        self.settings = settings
        self.period = period
        finite = np.flatnonzero(np.isfinite(robot.q_min) & np.isfinite(robot.q_max))
        coords = finite if settings.coordinates is None else np.asarray(settings.coordinates, dtype=int)
        bad = [c for c in coords if c < 0 or c >= robot.n or c not in finite]
        if bad:
            raise ValueError(f"joint_limits.coordinates: {bad} are not coordinates with finite limits")
        self.coordinates = np.asarray(coords, dtype=np.int64)
        self.q_min = robot.q_min[coords]
        self.q_max = robot.q_max[coords]
        self.n = robot.n
        self._caspr = form == "caspr"
        self._k1 = float(settings.k1)
        self.period = float(period)
        self._kernel = WorkspaceEntry(kernels.joint_limits)  # no numba dispatch per tick

    def margin(self, q: np.ndarray) -> tuple[float, int, float]:
        """(h, worst coordinate, gradient sign) at q."""
        h, j, sign = kernels.joint_limit_margin(q, self.coordinates, self.q_min, self.q_max)
        return float(h), int(j), float(sign)

    def evaluate(self, terms, need_gradient: bool = True) -> AvoidanceResult:
        """h, ∇h, weight, q̈_a and hard row at this tick (∇h = ±e_j is always known)."""
        s = self.settings
        q, v = terms.q, terms.v
        h, j, grad, qdd = self._kernel(
            q, v, q, v, self.coordinates, self.q_min, self.q_max, self._k1, self.period, self._caspr
        )
        return AvoidanceResult(
            name=self.name,
            h=h,
            gradient=grad,
            weight=sigmoid_weight(h, s.buffer, s.lambda_w),
            qdd=qdd,
            hard_active=hard_row_active(h, s.hard_limit, s.hard_band),
            epsilon=s.epsilon,
            diagnostics={"joint_limit_margin": h},
            detail={"coordinate": int(j)},
        )
