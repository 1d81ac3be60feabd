"""Avoidance of undesirable situations (TCST 2023 §V.C): what every avoidance function
returns, and how several are combined.

Each function h(q) (larger is better) yields

* the avoiding acceleration (the paper's eq. for q̈_A): q̈_a = (k₁ ∇hᵀ − q̇) / T_s;
* a weight w ∈ [0, 1] in the combination q̈_A = Σ_i w_i q̈_a,i (the paper's weighted form;
  manipulability has w = 1, distance-type functions the sigmoid
  w = 1 / (1 + exp(λ_w (h − ε_buf))));
* a hard velocity-level row ∇h (q̇ + T_s q̈) ≥ ε, active while h ≤ h_min + Δh (the paper's
  hard linear constraint, with q̇ = q̇_p + T_s q̈).

``form="caspr"`` (``ControllerSettings.avoidance_form``) switches the first two to CASPR's
``ReactiveQPController``: q̈_a = k₁ (∇hᵀ − q̇) / T_s, and q̈_A = (Σ_i w_i q̈_a,i) / n with n the
number of joints (CASPR divides by n although its comment says "average"). With k₁ = 1 the
only difference is the 1/n: the −q̇/T_s damping inside q̈_a is n times weaker. The weights,
triggers and hard rows stay as above (CASPR switches its terms on and off by binary triggers).

The functions are plain objects evaluated on a :class:`~drake_cable.model.robot.TickTerms`,
free of the systems framework. Each returns an :class:`AvoidanceResult` that carries everything
the tick needs from it, in the same form for every function (pink's tasks and limits): its
avoiding acceleration and weight, its hard row (:meth:`AvoidanceResult.hard_row`) and the
diagnostics entries it reports; the assembler (:class:`~drake_cable.control.reactive.ReactiveLaw`)
stacks them without knowing which function is which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drake_cable.config.controller import AVOIDANCE_FORMS
from drake_cable.kernels.small_linalg import add_into, add_scaled_into

__all__ = [
    "AVOIDANCE_FORMS",
    "AvoidanceResult",
    "avoiding_acceleration",
    "combine",
    "hard_row_active",
    "sigmoid_weight",
]


@dataclass(slots=True)
class AvoidanceResult:
    """One avoidance function evaluated at one tick.

    Attributes:
        name: the function's name.
        h: h(q). gradient: (n,) ∂h/∂q.
        weight: w in q̈_A = Σ w_i q̈_a,i.
        qdd: (n,) the avoiding acceleration q̈_a = (k₁∇hᵀ − q̇)/T_s.
        hard_active: whether the hard row ∇h(q̇ + T_s q̈) ≥ ε is imposed this tick.
        epsilon: ε of the hard row (minimum rate of increase of h).
        diagnostics: the entries of the controller's diagnostics vector this function reports
            (field name → value, see :mod:`drake_cable.control.diagnostics`).
        detail: function-specific extras (e.g. the closest pair).
    """

    name: str
    h: float
    gradient: np.ndarray
    weight: float
    qdd: np.ndarray
    hard_active: bool
    epsilon: float
    detail: dict
    diagnostics: dict = field(default_factory=dict)

    def hard_row(self, period: float, v: np.ndarray) -> tuple[np.ndarray, float] | None:
        """The hard row ∇h (q̇ + T_s q̈) ≥ ε as (row, lower) in T_s ∇h q̈ ≥ ε − ∇h q̇, or None
        when it is not imposed this tick (or ∇h vanishes)."""
        if not (self.hard_active and np.any(self.gradient)):
            return None
        return period * self.gradient, self.epsilon - self.gradient @ v


def sigmoid_weight(h: float, buffer: float, lambda_w: float) -> float:
    """w = 1 / (1 + exp(λ_w (h − ε_buf))): ≈ 0 well above the buffer, → 1 below it."""
    z = lambda_w * (h - buffer)
    if z > 700.0:
        return 0.0
    return 1.0 / (1.0 + math.exp(z))


def avoiding_acceleration(
    gradient: np.ndarray, v: np.ndarray, k1: float, period: float, form: str = "paper"
) -> np.ndarray:
    """q̈_a = (k₁ ∇hᵀ − q̇) / T_s (TCST 2023, eq. for the avoiding acceleration), or
    k₁ (∇hᵀ − q̇) / T_s for ``form="caspr"``."""
    if form == "caspr":
        return k1 * (gradient - v) / period
    return (k1 * gradient - v) / period


def hard_row_active(h: float, hard_limit: float | None, hard_band: float) -> bool:
    """The hard row is imposed while h ≤ h_min + Δh (and never when h_min is None)."""
    return hard_limit is not None and h <= hard_limit + hard_band


def combine(results: list[AvoidanceResult], n: int, form: str = "paper") -> np.ndarray:
    """q̈_A = Σ_i w_i q̈_a,i, or that sum divided by n for ``form="caspr"`` (zero when there is
    no avoidance function)."""
    qdd = np.zeros(n)
    for r in results:  # compiled sums: numpy's small-array dispatch costs more than the sum
        if r.weight == 1.0:  # 1.0 · q̈_a is q̈_a itself: no product
            add_into(qdd, np.ascontiguousarray(r.qdd, dtype=float))
        elif r.weight > 0.0:
            add_scaled_into(qdd, float(r.weight), np.ascontiguousarray(r.qdd, dtype=float))
    if form == "caspr":
        qdd /= n
    return qdd
