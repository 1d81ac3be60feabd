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
from drake_cable.control.avoidance import AvoidanceTerm, hard_row_fields
from drake_cable.kernels import avoidance as kernels
from drake_cable.kernels.entry import WorkspaceEntry


class JointLimitAvoidance(AvoidanceTerm):
    """h(q) = the worst margin to the joint limits; see the module docstring."""

    name = "joint_limits"
    diagnostic_h = "joint_limit_margin"
    detail_key = "coordinate"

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
        self.kernel_data = kernels.JointLimitsData(
            self.coordinates,
            np.ascontiguousarray(self.q_min, dtype=float),
            np.ascontiguousarray(self.q_max, dtype=float),
            float(settings.k1),
            float(period),
            form == "caspr",
            float(settings.buffer),
            float(settings.lambda_w),
            *hard_row_fields(settings),
        )
        self._kernel = WorkspaceEntry(kernels.joint_limits_into)  # no numba dispatch per tick

    def margin(self, q: np.ndarray) -> tuple[float, int, float]:
        """(h, worst coordinate, gradient sign) at q."""
        h, j, sign = kernels.joint_limit_margin(q, self.coordinates, self.q_min, self.q_max)
        return float(h), int(j), float(sign)

    def evaluate_into(self, terms, need_gradient: bool, slots, i: int) -> None:
        """h, w, hard row, ∇h = ±e_j (always known) and q̈_a into slot ``i``; the slot's index
        is the worst coordinate j."""
        self._kernel(terms.q, terms.v, self.kernel_data, terms.q, terms.v, slots, i)
