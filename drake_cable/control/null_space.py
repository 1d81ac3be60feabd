"""The null-space damping / posture term of the reactive QP (ours: the paper has none).

The paper's cost (TCST 2023 eq. (21)) is V = g_t + α g_f + β g_a. Its tracking target q̈_T
(eqs. (20), (22), (23)) fixes the task part of q̈ and leaves the self-motion, the part in the null
space of J, to the null-space term (I − J_W⁺J) D J_W⁺ b, which only scales the task's own
acceleration: with D = 0 nothing acts on a self-motion velocity once it is there. On highly
redundant multilink robots whose light links are unstable under held tensions (8S_neck: 24
joints, r = 3) the self-motion then grows between ticks until the simulation diverges.

This term adds one more quadratic to the cost,

    V = g_t + α g_f + β g_a + γ g_n,   g_n = ‖N (q̈ − q̈_P)‖²,   N = I − J_W⁺ J,
    q̈_P = −(κ_d / T_s) q̇ − (κ_p / T_s²) (q − q_P),

with J_W⁺ = W_q⁻¹Jᵀ(J W_q⁻¹Jᵀ)⁻¹ (the paper's weighted pseudo-inverse; N is the null-space
projector of eq. (22)), q_P a posture (by default the run's start pose) and the gains given per
tick: κ_d = 1 removes the whole self-motion velocity in one tick (the −q̇_p/T_s of the paper's
avoiding acceleration, eq. (32)), κ_p the share of the posture error closed per tick². In the QP
of eq. (25) (decision z = [q̈; a]) it adds γ NᵀN to the q̈ block of the Hessian and
−γ NᵀN q̈_P to the q̈ part of the linear term (:meth:`NullSpaceCost.hessian`,
:meth:`NullSpaceCost.gradient`); the constraints are unchanged.

Why it leaves the task alone: with W_q = I, N is the orthogonal projector onto null(J) and
I − N onto range(Jᵀ), so g_t + γ g_n splits into ‖(I − N)(q̈ − q̈_T)‖² + ‖N(q̈ − q̈_T)‖² +
γ‖N(q̈ − q̈_P)‖²: without active bounds the task part of q̈ is still (I − N)q̈_T, and the
self-motion part becomes (N q̈_T + γ N q̈_P)/(1 + γ). With W_q ≠ I, N is oblique and the split
is only approximate. With γ = 0 the term is not built and the QP is the paper's, bit for bit.

Why gains per tick: the target is met only at the tick's instant and the actuation is then
held, so what the term can do is a correction per tick (κ_d = 1: the velocity gone after one
tick), the same at 100 Hz and at 1 kHz, not gains in 1/s² whose effect depends on the rate. A
mode that grows between ticks as e^{ωt} under the held actuation (a light link, as in 8S_neck)
is held by such a correction only while ωT_s stays about 1 or below (docs/choices.md).

Like an avoidance function (:mod:`~drake_cable.control.avoidance`) the term is a plain object
evaluated on the tick's :class:`~drake_cable.model.tick_terms.TickTerms`; it returns a
:class:`NullSpaceCost` that the assembler (:class:`~drake_cable.control.reactive.ReactiveLaw`)
hands to the QP in a list of cost terms, without knowing which term it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_cable.config.controller import NullSpaceSettings
from drake_cable.control.tracking import weighted_pseudoinverse

__all__ = ["NullSpaceCost", "NullSpaceDamping", "null_space_projector", "posture_acceleration"]


def null_space_projector(J: np.ndarray, w_inv: np.ndarray, damping: float = 0.0) -> np.ndarray:
    """N = I − J_W⁺ J (n, n), J_W⁺ the weighted pseudo-inverse (a pseudo-inverse where J loses
    rank, so N then also spans the lost direction); with ``damping`` δ > 0 the damped J_W⁺ of
    :mod:`~drake_cable.control.tracking`, so that N takes over, smoothly, the directions the
    damped tracking gives up near a singular pose."""
    n = J.shape[1]
    return np.eye(n) - weighted_pseudoinverse(J, w_inv, damping) @ J


def posture_acceleration(q, v, posture, damping: float, stiffness: float, period: float) -> np.ndarray:
    """q̈_P = −(κ_d/T_s) q̇ − (κ_p/T_s²)(q − q_P) [rad/s² or m/s²], model order."""
    return -(damping / period) * np.asarray(v) - (stiffness / (period * period)) * (
        np.asarray(q) - np.asarray(posture)
    )


@dataclass
class NullSpaceCost:
    """One tick's γ‖N (q̈ − q̈_P)‖² (see the module docstring).

    Attributes:
        name: the term's name. weight: γ. projector: N (n, n). target: q̈_P (n,).
    """

    name: str
    weight: float
    projector: np.ndarray
    target: np.ndarray

    def hessian(self) -> np.ndarray:
        """γ NᵀN: added to the q̈ block of the QP's Hessian (the cost is ½ zᵀHz + cᵀz)."""
        N = self.projector
        return self.weight * (N.T @ N)

    def gradient(self, hessian: np.ndarray | None = None) -> np.ndarray:
        """−γ NᵀN q̈_P: added to the q̈ part of the QP's linear term."""
        H = self.hessian() if hessian is None else hessian
        return -(H @ self.target)


class NullSpaceDamping:
    """The null-space damping / posture term of one robot (module docstring).

    Args:
        robot: the :class:`~drake_cable.model.robot.CableRobot`.
        settings: its :class:`~drake_cable.config.controller.NullSpaceSettings`.
        period: T_s [s]. w_inv: (n,) the diagonal of W_q⁻¹. damping: δ of the tracking's
            damped pseudo-inverse (``ControllerSettings.pseudoinverse_damping``), used for N too.
        posture: q_P (n,), model order (``settings.posture`` when given, else this, the start pose).
    """

    name = "null_space"

    def __init__(
        self,
        robot,
        settings: NullSpaceSettings,
        period: float,
        w_inv: np.ndarray,
        posture,
        damping: float = 0.0,
    ):
        n = robot.n
        chosen = settings.posture if settings.posture is not None else posture
        q_P = np.asarray(robot.q_initial if chosen is None else chosen, dtype=float)
        if q_P.shape != (n,) or not np.all(np.isfinite(q_P)):
            raise ValueError(
                f"null_space.posture: expected {n} finite values (one per joint), got {list(np.ravel(q_P))}"
            )
        self.posture = q_P
        self.settings = settings
        self.period = period
        self.w_inv = np.asarray(w_inv, dtype=float)
        self.pinv_damping = damping

    def evaluate(self, terms) -> NullSpaceCost:
        """The term at this tick (J, q, q̇ from ``terms``)."""
        s = self.settings
        return NullSpaceCost(
            name=self.name,
            weight=s.weight,
            projector=null_space_projector(terms.J, self.w_inv, self.pinv_damping),
            target=posture_acceleration(terms.q, terms.v, self.posture, s.damping, s.stiffness, self.period),
        )
