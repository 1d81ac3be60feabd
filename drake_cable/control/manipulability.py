"""Avoidance of low manipulability: the unilateral dexterity K(q) (TCST 2023, eq. for K,
after Kurtz & Hayward 1994).

    K(q) = (σ_min / σ_max) · √(m+1) · η_min / √(η_min² + 1)

with σ the singular values of L_c, the cable Jacobian restricted to the **cable-driven
coordinates** (those without a direct actuator: all of BMArm's, SpiderArm's platform q1-q6,
FASTKIT's platform q5-q7), and η_min the smallest entry of n̂ = n/‖n‖, n = (I − L_c L_c⁺) 1_m,
the all-ones vector projected onto null(L_cᵀ) (the cable-force null space; the paper writes
"the null space of L"). On the full L of a hybrid robot K would be identically 0 (SpiderArm) or
undefined (FASTKIT), because directly actuated columns of L are zero or square it off. When the
projection vanishes (no cable redundancy) K = 0. When dim null(L_cᵀ) > 1 (BMArm: 2) this single
projected vector is used, as in the paper and CASPR.

∇K is a forward finite difference (step ``step``) over the coordinates the cable lengths depend
on (``CableRobot.cable_affected_coordinates``); other coordinates cannot change K.
"""


import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from drake_cable.control.avoidance import AvoidanceResult, avoiding_acceleration, hard_row_active


@dataclass
class ManipulabilitySettings:
    """Settings of the manipulability avoidance (values the paper leaves open are ours).

    Attributes:
        enabled: include the term.
        k1: gain k₁ of q̈_a = (k₁∇K − q̇)/T_s [rad/s per unit ∇K].
        hard_limit: K_min of the hard row, or None for no hard row (CASPR: none).
        hard_band: Δh: the row is imposed while K ≤ K_min + Δh.
        epsilon: ε, the minimum rate of increase of K imposed by the hard row [1/s].
        step: finite-difference step of ∇K [rad or m].
    """

    enabled: bool = True
    k1: float = 1.0
    hard_limit: float | None = None
    hard_band: float = 0.0
    epsilon: float = 0.0
    step: float = 1e-6


@njit(cache=True)
def _unilateral_dexterity(L_c):
    m = L_c.shape[0]
    U, sv, _ = np.linalg.svd(L_c, full_matrices=False)
    if not sv[0] > 0.0:
        return 0.0
    rank = 0
    for s in sv:
        if s > 1e-12 * sv[0]:
            rank += 1
    n = np.ones(m)
    for k in range(rank):
        dot = 0.0
        for i in range(m):
            dot += U[i, k]
        for i in range(m):
            n[i] -= U[i, k] * dot
    norm = math.sqrt(np.sum(n * n))
    if norm < 1e-12:
        return 0.0
    eta = np.min(n) / norm
    return sv[-1] / sv[0] * math.sqrt(m + 1) * eta / math.sqrt(eta * eta + 1.0)


def unilateral_dexterity(L_c: np.ndarray) -> float:
    """K of a cable Jacobian restricted to the cable-driven coordinates, (m, n_c)."""
    return float(_unilateral_dexterity(np.ascontiguousarray(L_c, dtype=float)))


class ManipulabilityAvoidance:
    """h(q) = K(q); see the module docstring."""

    name = "manipulability"

    def __init__(self, robot, settings: ManipulabilitySettings, period: float):
        self.robot = robot
        self.settings = settings
        self.period = period
        self.columns = robot.cable_driven_coordinates
        self.fd_coordinates = np.intersect1d(robot.cable_affected_coordinates, np.arange(robot.n))

    def value(self, L: np.ndarray) -> float:
        """K from a full (m, n) cable Jacobian."""
        return unilateral_dexterity(L[:, self.columns])

    def gradient(self, q: np.ndarray, K: float) -> np.ndarray:
        """Forward-difference ∇K at q. Uses the robot's private context and leaves it at q."""
        robot = self.robot
        grad = np.zeros(robot.n)
        h = self.settings.step
        qh = q.copy()
        for j in self.fd_coordinates:
            qh[j] = q[j] + h
            grad[j] = (_unilateral_dexterity(robot.cable_jacobian_fast(qh)[:, self.columns]) - K) / h
            qh[j] = q[j]
        robot.set_state(q)
        return grad

    def evaluate(self, terms, need_gradient: bool = True) -> AvoidanceResult:
        """h, ∇h, weight, q̈_a and hard row at this tick; ∇h only if ``need_gradient`` or the
        hard row is active (else zeros)."""
        s = self.settings
        K = self.value(terms.L)
        hard = hard_row_active(K, s.hard_limit, s.hard_band)
        grad = self.gradient(terms.q, K) if (need_gradient or hard) else np.zeros(self.robot.n)
        return AvoidanceResult(
            name=self.name,
            h=K,
            gradient=grad,
            weight=1.0,
            qdd=avoiding_acceleration(grad, terms.v, s.k1, self.period),
            hard_active=hard,
            epsilon=s.epsilon,
            detail={},
        )
