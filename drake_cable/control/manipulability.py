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

∇K is analytic: ∂L/∂q from :mod:`drake_cable.model.cable_derivatives`, then the perturbation of
the singular values, of the range projector and of η (``_dexterity_and_gradient``); a test checks
it against central differences of K.
"""

import math

import numpy as np
from numba import njit

from drake_cable.config.controller import ManipulabilitySettings
from drake_cable.control.avoidance import AvoidanceResult, avoiding_acceleration, hard_row_active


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


@njit(cache=True)
def _dexterity_and_gradient(L_c, dL_c):
    """K(L_c) and ∇K from dL_c[j] = ∂L_c/∂q_j (analytic: perturbation of the singular values,
    of the projector P = UUᵀ onto range(L_c), dP = (I − P) dL L⁺ + L⁺ᵀ dLᵀ (I − P), and of
    η = n̂_i* at the minimising entry i*)."""
    m, c = L_c.shape
    nq = dL_c.shape[0]
    grad = np.zeros(nq)
    U, sv, Vt = np.linalg.svd(L_c, full_matrices=False)
    if not sv[0] > 0.0 or sv[-1] <= 1e-12 * sv[0]:
        return 0.0, grad
    ones = np.ones(m)
    n = ones - U @ (U.T @ ones)
    norm = math.sqrt(np.sum(n * n))
    if norm < 1e-12:
        return 0.0, grad
    nh = n / norm
    i_star = np.argmin(nh)
    eta = nh[i_star]
    g = eta / math.sqrt(eta * eta + 1.0)
    dg = 1.0 / (eta * eta + 1.0) ** 1.5
    ratio = sv[-1] / sv[0]
    scale = math.sqrt(m + 1)
    K = ratio * scale * g
    y = Vt.T @ ((U.T @ ones) / sv)  # L⁺ 1
    W = U / sv  # L⁺ᵀ = U Σ⁻¹ Vᵀ, applied as W @ (Vt @ x)
    u1, v1 = U[:, 0].copy(), Vt[0].copy()
    uc, vc = U[:, -1].copy(), Vt[-1].copy()
    for j in range(nq):
        dL = dL_c[j]
        d_max = u1 @ (dL @ v1)
        d_min = uc @ (dL @ vc)
        a = dL @ y
        a = a - U @ (U.T @ a)  # (I − P) dL L⁺ 1
        b = W @ (Vt @ (dL.T @ n))  # L⁺ᵀ dLᵀ (I − P) 1
        dn = -(a + b)
        dnh = (dn - nh * (nh @ dn)) / norm
        d_ratio = d_min / sv[0] - sv[-1] * d_max / (sv[0] * sv[0])
        grad[j] = scale * (d_ratio * g + ratio * dg * dnh[i_star])
    return K, grad


def unilateral_dexterity(L_c: np.ndarray) -> float:
    """K of a cable Jacobian restricted to the cable-driven coordinates, (m, n_c)."""
    return float(_unilateral_dexterity(np.ascontiguousarray(L_c, dtype=float)))


class ManipulabilityAvoidance:
    """h(q) = K(q); see the module docstring."""

    name = "manipulability"

    def __init__(self, robot, settings: ManipulabilitySettings, period: float, form: str = "paper"):
        self.form = form  # "paper" or "caspr" (see drake_cable.control.avoidance)
        self.robot = robot
        self.settings = settings
        self.period = period
        self.columns = robot.cable_driven_coordinates
        if robot.m == 0 or len(self.columns) == 0:
            raise ValueError(
                f"manipulability: {robot.name} has no cables or no cable-driven coordinates, so K(q) is "
                "undefined; disable controller.manipulability"
            )

    def value(self, L: np.ndarray) -> float:
        """K from a full (m, n) cable Jacobian."""
        return unilateral_dexterity(L[:, self.columns])

    def value_and_gradient(self, terms) -> tuple[float, np.ndarray]:
        """K and the analytic ∇K at the tick's state (uses ∂L/∂q from the robot)."""
        D = self.robot.cable_jacobian_derivative(terms)
        L_c = np.ascontiguousarray(terms.L[:, self.columns])
        dL_c = np.ascontiguousarray(D[:, :, self.columns])
        K, grad = _dexterity_and_gradient(L_c, dL_c)
        return float(K), grad

    def evaluate(self, terms, need_gradient: bool = True) -> AvoidanceResult:
        """h, ∇h, weight, q̈_a and hard row at this tick; ∇h only if ``need_gradient`` or the
        hard row is active (else zeros)."""
        s = self.settings
        hard_possible = s.hard_limit is not None
        if need_gradient or hard_possible:
            K, grad = self.value_and_gradient(terms)
        else:
            K, grad = self.value(terms.L), np.zeros(self.robot.n)
        hard = hard_row_active(K, s.hard_limit, s.hard_band)
        return AvoidanceResult(
            name=self.name,
            h=K,
            gradient=grad,
            weight=1.0,
            qdd=avoiding_acceleration(grad, terms.v, s.k1, self.period, self.form),
            hard_active=hard,
            epsilon=s.epsilon,
            diagnostics={"manipulability": K},
            detail={},
        )
