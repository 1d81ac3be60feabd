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

The posture may move: ``settings.posture_path`` gives q_P(t) as rows [t, q] (linear between
them); the target then follows its rate too, q̈_P = −(κ_d/T_s)(q̇ − q̇_P) − (κ_p/T_s²)(q − q_P),
so that the self-motion can be steered along a planned joint path (``drake-cable try`` plans
one where the start's posture cannot be kept, :mod:`drake_cable.control.held_path`). Without a path
the arithmetic is the fixed posture's, bit for bit.

Why it leaves the task alone: with W_q = I, N is the orthogonal projector onto null(J) and
I − N onto range(Jᵀ), so g_t + γ g_n splits into ‖(I − N)(q̈ − q̈_T)‖² + ‖N(q̈ − q̈_T)‖² +
γ‖N(q̈ − q̈_P)‖²: without active bounds the task part of q̈ is still (I − N)q̈_T, and the
self-motion part becomes (N q̈_T + γ N q̈_P)/(1 + γ). With W_q ≠ I, N is oblique and the split
is only approximate. With γ = 0 the term is not built and the QP is the paper's, bit for bit.

Why gains per tick: the target is met only at the tick's instant and the actuation is then
held, so what the term can do is a correction per tick (κ_d = 1: the velocity gone after one
tick), the same at 100 Hz and at 1 kHz, not gains in 1/s² whose effect depends on the rate. A
mode that grows between ticks as e^{ωt} under the held actuation (a light link, as in 8S_neck)
is held by such a correction only while ωT_s stays about 1 or below (docs/choices.md);
``settings.held_modes`` then replaces the scalar gains by matrices designed mode by mode for the
held tick (:func:`held_mode_gains`), linearised again at every tick's pose.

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
from drake_cable.model.statics import held_actuation_jacobian, minimum_norm_actuation

__all__ = [
    "NullSpaceCost",
    "NullSpaceDamping",
    "held_mode_gains",
    "null_space_projector",
    "posture_acceleration",
]

#: V of A = VΛV⁻¹ more ill-conditioned than this: the modes are not trusted, free-mass gains kept.
_MODES_COND_MAX = 1e8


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


def _tick_response(lam: complex, period: float):
    """One tick of d̈ = λd + u from d = 0, ḋ: (Φ₁₂, Φ₂₂, Γ₁, Γ₂), i.e. d(T) = Φ₁₂ḋ + Γ₁u,
    ḋ(T) = Φ₂₂ḋ + Γ₂u (u held): Φ₂₂ = cosh(√λ T), Φ₁₂ = Γ₂ = sinh(√λ T)/√λ,
    Γ₁ = (cosh(√λ T) − 1)/λ (complex λ allowed; their series where |λ|T² is small)."""
    T = period
    x = lam * T * T
    if abs(x) < 1e-3:
        s12 = T * (1.0 + x / 6.0 + x * x / 120.0)
        g1 = T * T / 2.0 * (1.0 + x / 12.0 + x * x / 360.0)
        c22 = 1.0 + x / 2.0 + x * x / 24.0
    else:
        w = np.sqrt(complex(lam))
        c22 = np.cosh(w * T)
        s12 = np.sinh(w * T) / w
        g1 = (c22 - 1.0) / lam
    return s12, c22, g1, s12


def held_mode_gains(A: np.ndarray, period: float, damping: float, stiffness: float):
    """(K_d [1/s], K_p [1/s²]), (n, n) each: the per-tick gains corrected for the modes of the
    held actuation, so that q̈_P = −K_d q̇ − K_p (q − q_P).

    Between two ticks a mode of A = ∂q̈/∂q (eigenvalue λ) evolves as d̈ = λd + u while the
    actuation is held (u: the tick's commanded acceleration). With the free-mass gains
    (κ_d/T_s, κ_p/T_s²) its per-tick closed loop has the poles of a free mass only for λ = 0; a
    mode with λT_s² of order 1 (ωT_s ≈ 1, a light link under large tensions) is then unstable.
    Here each mode gets the gains (k_p, k_d) whose sampled closed loop x_{k+1} = (F − G k) x_k,
    F = [[1, Φ₁₂], [0, Φ₂₂]], G = [Γ₁, Γ₂] (:func:`_tick_response`), has the characteristic
    polynomial that (κ_d, κ_p) give a free mass; K = V diag(k) V⁻¹ (real part). For A = 0 this
    is exactly (κ_d/T_s) I and (κ_p/T_s²) I. A mode that one held tick cannot steer (a
    resonance, ωT_s = π) or an ill-conditioned V keeps the free-mass gains."""
    n = A.shape[0]
    T = period
    free_d, free_p = damping / T, stiffness / (T * T)
    # the free mass's closed loop: trace and determinant of F0 − G0 k0
    trace0 = 2.0 - stiffness / 2.0 - damping
    det0 = (1.0 - stiffness / 2.0) * (1.0 - damping) + stiffness * (1.0 - damping / 2.0)
    lams, V = np.linalg.eig(A)
    if not np.all(np.isfinite(lams)) or np.linalg.cond(V) > _MODES_COND_MAX:
        return free_d * np.eye(n), free_p * np.eye(n)
    kd = np.full(n, free_d, dtype=complex)
    kp = np.full(n, free_p, dtype=complex)
    for i, lam in enumerate(lams):
        s12, c22, g1, g2 = _tick_response(complex(lam), T)
        # tr(F − Gk) = 1 + Φ₂₂ − (k_p Γ₁ + k_d Γ₂); det(F − Gk) = Φ₂₂ − k·adj(F)G
        system = np.array([[g1, g2], [c22 * g1 - s12 * g2, g2]])
        rhs = np.array([1.0 + c22 - trace0, c22 - det0])
        if abs(np.linalg.det(system)) < 1e-6 * T**3:
            continue
        kp[i], kd[i] = np.linalg.solve(system, rhs)
    V_inv = np.linalg.inv(V)
    return (V @ np.diag(kd) @ V_inv).real, (V @ np.diag(kp) @ V_inv).real


def _posture_path(rows: np.ndarray):
    """(times (k,), postures (k, n), rates (k−1, n)) of rows [t, q…] (checked by the settings)."""
    times, postures = rows[:, 0].copy(), rows[:, 1:].copy()
    rates = np.diff(postures, axis=0) / np.diff(times)[:, None]
    return times, postures, rates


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
        #: (times (k,), postures (k, n), rates (k − 1, n)) of ``settings.posture_path``, else None
        self.path = None
        if settings.posture_path is not None:
            rows = np.asarray(settings.posture_path, dtype=float)
            if rows.ndim != 2 or rows.shape[1] != n + 1:
                raise ValueError(
                    f"null_space.posture_path: expected rows [t, q_1, ..., q_{n}] ({n + 1} values), "
                    f"got rows of {rows.shape[-1]}"
                )
            self.path = _posture_path(rows)
            chosen = rows[0, 1:]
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
        #: (K_d, K_p) corrected for the held actuation's modes (``settings.held_modes``), else None.
        self.gains = None
        self.notes: list[str] = []
        self._robot = robot
        if settings.held_modes:
            self.gains = self._held_gains(q_P)
            if self.gains is None:
                self.gains = self._free_gains()
                self.notes.append(
                    "null_space.held_modes: no tensions hold the posture at rest, free-mass gains until a pose they hold"
                )

    def _free_gains(self):
        n, T, s = self._robot.n, self.period, self.settings
        return (s.damping / T) * np.eye(n), (s.stiffness / (T * T)) * np.eye(n)

    def _held_gains(self, q):
        """:func:`held_mode_gains` about q under its minimum-norm static tensions (None if none hold q)."""
        a0 = minimum_norm_actuation(self._robot, q)
        if a0 is None:
            return None
        A = held_actuation_jacobian(self._robot, q, a0)
        return held_mode_gains(A, self.period, self.settings.damping, self.settings.stiffness)

    def posture_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_P(t), q̇_P(t)) of the posture path (linear between rows; held outside them)."""
        times, postures, rates = self.path
        k = int(np.searchsorted(times, t, side="right")) - 1
        if k < 0:
            return postures[0], np.zeros_like(postures[0])
        if k >= len(times) - 1:
            return postures[-1], np.zeros_like(postures[-1])
        return postures[k] + (t - times[k]) * rates[k], rates[k]

    def evaluate(self, terms, t: float = 0.0) -> NullSpaceCost:
        """The term at this tick (J, q, q̇ from ``terms``; ``t`` [s] the tick's time, used by a
        posture path only)."""
        s = self.settings
        q_P, v = self.posture, terms.v
        if self.path is not None:  # the target follows the moving posture and its rate
            q_P, v_P = self.posture_at(t)
            v = terms.v - v_P
        if self.gains is None:
            target = posture_acceleration(terms.q, v, q_P, s.damping, s.stiffness, self.period)
        else:
            # the modes move with the pose and its tensions: linearised again at every tick (a
            # refresh every 2 ticks already lets 8S_neck's modes run away at 100 Hz)
            self.gains = self._held_gains(np.asarray(terms.q, dtype=float)) or self.gains
            K_d, K_p = self.gains
            # the cost meets γ/(1 + γ) of the target in the self-motion (module docstring):
            # scaled up, the self-motion gets the whole correction the gains are designed for
            full = (1.0 + s.weight) / s.weight
            target = -full * (K_d @ np.asarray(v) + K_p @ (np.asarray(terms.q) - q_P))
        return NullSpaceCost(
            name=self.name,
            weight=s.weight,
            projector=null_space_projector(terms.J, self.w_inv, self.pinv_damping),
            target=target,
        )
