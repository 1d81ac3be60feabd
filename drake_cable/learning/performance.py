"""The trajectory performance P(θ) of the iterative learning (TCST 2023 §VI.A, eq. for P).

    P(θ) = ρ_E P_E/P_E* + ρ_C P_C/P_C* + ρ_D P_D/P_D*,
    P_E = ‖E‖_F  (E = [e_0 … e_{N−1}], the operational errors; for a pose space the position
                  rows [m] and the rotation-vector rows [rad]),
    P_C = ‖A_C‖_F (cable tensions [N]),  P_D = ‖A_D‖_F (direct actuation; absent for an MCDR).

The normalisers P_X* come from one of three modes (the paper gives two, we add a third):

* ``baseline``: the parts of the θ₀ rollout, so that P(θ₀) = Σ ρ (cheap and deterministic;
  our default);
* ``running_min``: the minimum over every rollout so far (the paper's "min over the set of
  parameters computed so far"; non-stationary, so pattern search re-scores its centre);
* ``separate``: the minima found by three preliminary optimisations of P_E, P_C and P_D alone
  (the paper's "Algorithm 1 is run three times"; see :mod:`drake_cable.learning.ilc`).

A failed rollout scores P = +∞ whatever its parts.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from drake_cable.config.learning import ILCSettings

__all__ = ["PARTS", "Normalizer", "performance_parts", "phase_weights", "phases", "score"]

PARTS = ("E", "C", "D")


def performance_parts(trace: dict, m: int, p: int) -> dict[str, float]:
    """{"E": P_E, "C": P_C, "D": P_D (NaN if p = 0)} of one rollout's trace."""
    e = trace["e"]
    a = trace["a"]
    return {
        "E": float(np.sqrt(np.sum(e * e))),
        "C": float(np.sqrt(np.sum(a[:, :m] ** 2))),
        "D": float(np.sqrt(np.sum(a[:, m:] ** 2))) if p else math.nan,
    }


@dataclass
class Normalizer:
    """The normalisers P_X* of the current phase and how they are updated."""

    mode: str
    parts: tuple[str, ...]
    values: dict = field(default_factory=dict)  # part -> P_X*

    def observe(self, parts: dict[str, float], success: bool) -> None:
        """Account for one rollout (baseline: the first success sets the values; running_min:
        every success may lower them; separate: fixed beforehand)."""
        if not success:
            return
        if self.mode == "baseline" and not self.values:
            self.values = {k: parts[k] for k in self.parts}
        elif self.mode == "running_min":
            for k in self.parts:
                if math.isfinite(parts[k]):
                    self.values[k] = min(self.values.get(k, math.inf), parts[k])

    def ready(self) -> bool:
        return all(k in self.values for k in self.parts)

    def state_dict(self) -> dict:
        return {"mode": self.mode, "parts": list(self.parts), "values": dict(self.values)}

    @classmethod
    def from_state_dict(cls, state: dict) -> "Normalizer":
        return cls(state["mode"], tuple(state["parts"]), dict(state["values"]))


def score(
    parts: dict[str, float], success: bool, weights: dict[str, float], normalizer: Normalizer | None
) -> float:
    """P of one rollout: Σ ρ_X P_X / P_X* (P_X* = 1 without a normaliser), +∞ if it failed."""
    if not success:
        return math.inf
    total = 0.0
    for k, w in weights.items():
        value = parts[k]
        if not math.isfinite(value):
            return math.inf
        denom = 1.0 if normalizer is None else normalizer.values.get(k, 1.0)
        total += w * value / (denom if denom > 0 else 1.0)
    return total


def phases(settings: ILCSettings, parts: tuple[str, ...]) -> list[str]:
    """The learning's phases: ``main``, preceded by one preliminary run per part (``pre_E``, …)
    with normalisation ``separate``."""
    if settings.performance.normalization == "separate":
        return [f"pre_{p}" for p in parts] + ["main"]
    return ["main"]


def phase_weights(settings: ILCSettings, parts: tuple[str, ...], phase: str) -> dict[str, float]:
    """The weights ρ of P in ``phase``: the part alone in a preliminary run, else ρ_E, ρ_C, ρ_D."""
    if phase.startswith("pre_"):
        return {phase[4:]: 1.0}
    perf = settings.performance
    rho = {"E": perf.rho_e, "C": perf.rho_c, "D": perf.rho_d}
    return {p: rho[p] for p in parts}
