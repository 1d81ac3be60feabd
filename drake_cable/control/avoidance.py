"""Avoidance of undesirable situations (TCST 2023 §V.C): what every avoidance function
returns, and where several are combined.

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

The functions are plain objects (:class:`AvoidanceTerm`) evaluated on a
:class:`~drake_cable.model.robot.TickTerms`, free of the systems framework. Each fills one slot
of an :class:`AvoidanceSlots` with everything the tick needs from it, in the same form for
every function (pink's tasks and limits): h, its avoiding acceleration and weight, its hard row
and the diagnostics entries it reports; the assembler
(:func:`drake_cable.kernels.avoidance.stack_avoidance`, inside the tick's one compiled call)
stacks the slots without knowing which function filled which. ``evaluate`` gives the same
slot as an :class:`AvoidanceResult`, for inspection and tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_cable.config.controller import AVOIDANCE_FORMS
from drake_cable.control.diagnostics import DIAGNOSTIC_INDEX
from drake_cable.kernels import avoidance as kernels

__all__ = [
    "AVOIDANCE_FORMS",
    "AvoidanceResult",
    "AvoidanceSlots",
    "AvoidanceTerm",
    "hard_row_fields",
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


def hard_row_fields(settings) -> tuple[bool, float, float, float]:
    """The hard row's settings as the compiled bundles take them: (whether there is one, h_min
    (NaN if none), Δh, ε)."""
    limit = settings.hard_limit
    return (
        limit is not None,
        float(limit) if limit is not None else np.nan,
        float(settings.hard_band),
        float(settings.epsilon),
    )


class AvoidanceSlots:
    """One slot per avoidance function of ``terms`` (an n-joint robot's): the compiled bundle
    (:data:`drake_cable.kernels.avoidance.AvoidanceSlots`, ``bundle``) and the same arrays
    (``h``, ``weight``, ``hard``, ``index``, ``epsilon``, ``grad`` (count, n), ``qdd``
    (count, n)) for Python. ``terms``: the functions, in slot order (their diagnostics entries
    name the slots' ``diag_h``, ``diag_w``)."""

    def __init__(self, terms: list, n: int):
        count = len(terms)
        self.h = np.zeros(count)
        self.weight = np.zeros(count)
        self.hard = np.zeros(count, dtype=np.bool_)
        self.index = np.zeros(count, dtype=np.int64)
        self.epsilon = np.zeros(count)
        self.grad = np.zeros((count, n))
        self.qdd = np.zeros((count, n))
        diag_h = np.array([DIAGNOSTIC_INDEX[t.diagnostic_h] for t in terms], dtype=np.int64)
        diag_w = np.array(
            [DIAGNOSTIC_INDEX[t.diagnostic_weight] if t.diagnostic_weight else -1 for t in terms],
            dtype=np.int64,
        )
        self.bundle = kernels.AvoidanceSlots(
            self.h, self.weight, self.hard, self.index, self.epsilon, self.grad, self.qdd, diag_h, diag_w
        )

    def result(self, term, i: int) -> AvoidanceResult:
        """Slot ``i`` (filled by ``term``) as an :class:`AvoidanceResult` (copies)."""
        h, weight = float(self.h[i]), float(self.weight[i])
        diagnostics = {term.diagnostic_h: h}
        if term.diagnostic_weight:
            diagnostics[term.diagnostic_weight] = weight
        return AvoidanceResult(
            name=term.name,
            h=h,
            gradient=self.grad[i].copy(),
            weight=weight,
            qdd=self.qdd[i].copy(),
            hard_active=bool(self.hard[i]),
            epsilon=float(self.epsilon[i]),
            diagnostics=diagnostics,
            detail={term.detail_key: int(self.index[i])} if term.detail_key else {},
        )


class AvoidanceTerm:
    """What every avoidance function has: ``name``; the diagnostics entries of its h and its
    weight (``diagnostic_h``, ``diagnostic_weight``: names in
    :data:`~drake_cable.control.diagnostics.DIAGNOSTIC_FIELDS`, the latter None if it has none);
    ``detail_key``: the name of its slot's index in :attr:`AvoidanceResult.detail` (None: no
    index); ``kernel_data``: its compiled bundle; ``evaluate_into`` (its compiled tick into a
    slot) and, from it, ``evaluate``."""

    name: str
    diagnostic_h: str
    diagnostic_weight: str | None = None
    detail_key: str | None = None
    kernel_data: object = None

    def evaluate_into(self, terms, need_gradient: bool, slots, i: int) -> None:
        """Write this tick's h, weight, hard row, ε, ∇h and q̈_a into slot ``i`` of the
        compiled ``slots`` bundle."""
        raise NotImplementedError

    def evaluate(self, terms, need_gradient: bool = True) -> AvoidanceResult:
        """h, ∇h, weight, q̈_a and hard row at this tick (the slot the tick would fill)."""
        own = getattr(self, "_own_slots", None)
        if own is None:
            own = self._own_slots = AvoidanceSlots([self], len(terms.q))
        self.evaluate_into(terms, need_gradient, own.bundle, 0)
        return own.result(self, 0)
