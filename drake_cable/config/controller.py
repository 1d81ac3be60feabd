"""Settings of the reactive controller (a scenario's ``controller`` section) and of its three
avoidance functions, with their value checks (TCST 2023 Table III gives rate, K_p, K_d; the
values the paper leaves open are documented in docs/choices.md).

Plain dataclasses, loaded by ``pydrake.common.yaml.yaml_load_typed`` (so no ``from __future__
import annotations`` here). ``problems()`` lists what is wrong as ``(field, reason)`` pairs; the
scenario check prefixes them with ``controller.``. Sizes that depend on the robot (one gain per
operational coordinate, one weight per joint) are checked when the controller is built.
"""

from dataclasses import dataclass, field

from drake_cable.config.checks import Problems, finite, finite_list, integer, one_of, positive
from drake_cable.files.text import describe

__all__ = [
    "AVOIDANCE_FORMS",
    "SOLVERS",
    "ControllerSettings",
    "InterferenceSettings",
    "JointLimitSettings",
    "ManipulabilitySettings",
    "NullSpaceSettings",
]

#: QP backends (:mod:`drake_cable.control.solvers` implements each).
SOLVERS = ("daqp", "clarabel", "osqp", "proxsuite")
#: The avoiding-acceleration and combination forms (see :mod:`drake_cable.control.avoidance`).
AVOIDANCE_FORMS = ("paper", "caspr")
#: Largest control rate [Hz].
MAX_RATE_HZ = 10_000.0
_GAIN_MAX = 1e12


def _optional_limit(value, name: str, problems: Problems) -> None:
    if value is not None:
        reason = finite(value, -_GAIN_MAX, _GAIN_MAX)
        if reason:
            problems.append((name, reason + " (or null for no hard row)"))


@dataclass
class ManipulabilitySettings:
    """Settings of the manipulability avoidance (values the paper leaves open are ours).

    Attributes:
        enabled: include the term.
        k1: gain k₁ of q̈_a = (k₁∇K − q̇)/T_s [rad/s per unit ∇K], ≥ 0.
        hard_limit: K_min of the hard row, or None for no hard row (CASPR: none).
        hard_band: Δh: the row is imposed while K ≤ K_min + Δh, ≥ 0.
        epsilon: ε, the minimum rate of increase of K imposed by the hard row [1/s], ≥ 0.
    """

    enabled: bool = True
    k1: float = 1.0
    hard_limit: float | None = None
    hard_band: float = 0.0
    epsilon: float = 0.0

    def problems(self) -> Problems:
        out: Problems = []
        for name in ("k1", "hard_band", "epsilon"):
            reason = finite(getattr(self, name), 0.0, _GAIN_MAX)
            if reason:
                out.append((name, reason))
        _optional_limit(self.hard_limit, "hard_limit", out)
        return out


@dataclass
class InterferenceSettings:
    """Settings of the interference avoidance (TCST 2023: buffer 0.2 m and hard limit 0.1 m for
    SpiderArm; λ_w, k₁, the hard band and ε are not given, ours are documented in docs/).

    Attributes:
        enabled: include the term.
        cable_bodies: bodies whose segments are checked against every cable segment.
        body_pairs: [body_a, body_b] pairs whose segments are checked against each other.
        buffer: ε_buf of the sigmoid weight [m], ≥ 0.
        lambda_w: λ_w of the sigmoid weight [1/m], > 0.
        k1: gain of q̈_a = (k₁∇δ − q̇)/T_s [1/s], ≥ 0.
        hard_limit: δ below which the run is stopped (the paper's hard limit) [m], ≥ 0.
        hard_band: the hard row ∇δ(q̇ + T_s q̈) ≥ ε is imposed while δ_min ≤ hard_limit + hard_band [m].
        epsilon: ε of the hard row [m/s], ≥ 0.
    """

    enabled: bool = False
    cable_bodies: list[str] = field(default_factory=list)
    body_pairs: list[list[str]] = field(default_factory=list)
    buffer: float = 0.2
    lambda_w: float = 200.0
    k1: float = 1.0
    hard_limit: float = 0.1
    hard_band: float = 0.02
    epsilon: float = 0.0

    def problems(self) -> Problems:
        out: Problems = []
        for name in ("buffer", "k1", "hard_limit", "hard_band", "epsilon"):
            reason = finite(getattr(self, name), 0.0, _GAIN_MAX)
            if reason:
                out.append((name, reason))
        reason = positive(self.lambda_w, _GAIN_MAX)
        if reason:
            out.append(("lambda_w", reason))
        if not all(isinstance(b, str) and b for b in self.cable_bodies):
            out.append(("cable_bodies", "must be a list of body names"))
        if not all(
            isinstance(p, (list, tuple)) and len(p) == 2 and all(isinstance(b, str) and b for b in p)
            for p in self.body_pairs
        ):
            out.append(("body_pairs", "must be a list of [body_a, body_b] pairs of body names"))
        return out


@dataclass
class JointLimitSettings:
    """Settings of the joint-limit avoidance (values the paper leaves open are ours).

    Attributes:
        enabled: include the term.
        coordinates: model-order coordinate indices to guard (default: all with finite limits).
        buffer: margin at which the weight reaches ½ [rad or m], ≥ 0.
        lambda_w: steepness of the weight [1/rad or 1/m], > 0.
        k1: gain of q̈_a = (k₁∇h − q̇)/T_s [1/s], ≥ 0.
        hard_limit: margin of the hard row (0 = at the limit), or None for no hard row.
        hard_band: the hard row is imposed while h ≤ hard_limit + hard_band, ≥ 0.
        epsilon: ε, minimum rate of increase of the margin imposed by the hard row, ≥ 0.
    """

    enabled: bool = False
    coordinates: list[int] | None = None
    buffer: float = 0.1
    lambda_w: float = 100.0
    k1: float = 1.0
    hard_limit: float | None = 0.0
    hard_band: float = 0.02
    epsilon: float = 0.0

    def problems(self) -> Problems:
        out: Problems = []
        for name in ("buffer", "k1", "hard_band", "epsilon"):
            reason = finite(getattr(self, name), 0.0, _GAIN_MAX)
            if reason:
                out.append((name, reason))
        reason = positive(self.lambda_w, _GAIN_MAX)
        if reason:
            out.append(("lambda_w", reason))
        _optional_limit(self.hard_limit, "hard_limit", out)
        if self.coordinates is not None:
            bad = [c for c in self.coordinates if integer(c, 0, 10_000)]
            if bad:
                out.append(("coordinates", f"must be coordinate indices (integers >= 0), got {bad}"))
        return out


@dataclass
class NullSpaceSettings:
    """Settings of the null-space damping / posture term (ours; the paper has none, see
    :mod:`drake_cable.control.null_space` for the math and docs/choices.md for the defaults).

    The term adds γ‖N (q̈ − q̈_P)‖² to the reactive QP's cost, N = I − J_W⁺J, with
    q̈_P = −(κ_d/T_s) q̇ − (κ_p/T_s²)(q − q_P): it damps the self-motion the task leaves free and
    pulls it towards a posture, without acting on the task.

    Attributes:
        weight: γ ≥ 0, its weight in the cost (0: the term is off, the paper's QP unchanged).
        damping: κ_d ≥ 0, the share of the self-motion velocity the target removes per tick
            (1: all of it, as the −q̇/T_s of the paper's avoiding acceleration).
        stiffness: κ_p ≥ 0, the share of the posture error the target closes per tick² (0: pure
            damping, no posture).
        posture: q_P (model order, one entry per joint), or None for the run's start pose.
        posture_path: a moving posture q_P(t) instead: rows [t, q_1, …, q_n] (t [s], strictly
            increasing; q in model order), linear between rows, the first row before it and the
            last after it; the target then also follows its rate: q̈_P = −(κ_d/T_s)(q̇ − q̇_P)
            − (κ_p/T_s²)(q − q_P). ``drake-cable try`` writes one where the start's posture cannot
            be kept (:mod:`drake_cable.control.held_path`). None: the fixed posture.
        held_modes: correct the per-tick gains for the modes that the held actuation leaves
            growing or oscillating between ticks (A = ∂q̈/∂q at q_P under its static tensions;
            :func:`~drake_cable.control.null_space.held_mode_gains`): every mode then gets the
            sampled closed loop that κ_d, κ_p give a free mass. False: the gains κ_d/T_s, κ_p/T_s².
    """

    weight: float = 0.0
    damping: float = 1.0
    stiffness: float = 0.0
    posture: list[float] | None = None
    posture_path: list[list[float]] | None = None
    held_modes: bool = False

    def problems(self) -> Problems:
        out: Problems = []
        for name in ("weight", "damping", "stiffness"):
            reason = finite(getattr(self, name), 0.0, _GAIN_MAX)
            if reason:
                out.append((name, reason))
        if self.posture is not None:
            reason = finite_list(self.posture, None, -1e6, 1e6)
            if reason is None and not self.posture:
                reason = "must have one entry per joint (or null for the start pose)"
            if reason:
                out.append(("posture", reason))
        if self.posture_path is not None:
            reason = _posture_path_problem(self.posture_path)
            if reason is None and self.posture is not None:
                reason = "give posture or posture_path, not both"
            if reason:
                out.append(("posture_path", reason))
        return out


def _posture_path_problem(rows) -> str | None:
    """Why ``rows`` are not rows [t, q_1, …, q_n] of one length ≥ 2, finite, t strictly increasing."""
    if not rows:
        return "must be a non-empty list of rows [t, q_1, ..., q_n]"
    width = len(rows[0])
    for i, row in enumerate(rows):
        if len(row) != width or width < 2:
            return f"row {i}: expected [t, q_1, ..., q_n] like row 0 ({width} values), got {len(row)} values"
        reason = finite_list(row, None, -1e6, 1e6)
        if reason:
            return f"row {i}: {reason}"
        if i and not row[0] > rows[i - 1][0]:
            return f"row {i}: times must increase strictly, got {rows[i - 1][0]} then {row[0]}"
    return None


@dataclass
class ControllerSettings:
    """Settings of the reactive controller (TCST 2023 Table III gives rate, K_p, K_d, α, β).

    Attributes:
        rate_hz: control rate (100 or 200 in the paper) [Hz], in (0, 10000]; T_s = 1/rate_hz.
        kp, kd: diagonal PD gains, one per operational coordinate or one for all of them
            (kp > 0, kd ≥ 0).
        kp_orientation, kd_orientation: for a space with orientation rows, their gains
            (one value, or one per orientation row; override those entries of kp, kd).
        w_q: diagonal of the joint weight W_q of the weighted pseudo-inverse (default ones; > 0).
        w_a: diagonal of the actuation weight W_a (default ones; > 0).
        solver: QP backend (daqp, clarabel, osqp, proxsuite).
        avoidance_form: ``paper`` (q̈_a = (k₁∇hᵀ − q̇)/T_s, q̈_A = Σ w_i q̈_a,i) or ``caspr``
            (k₁(∇hᵀ − q̇)/T_s, the sum divided by n), see :mod:`drake_cable.control.avoidance`.
        manipulability, interference, joint_limits: the avoidance functions.
        null_space: the null-space damping / posture term (off unless its weight is > 0).
        pseudoinverse_damping: δ ≥ 0 of the damped pseudo-inverse in the tracking target,
            J_W⁺ = W_q⁻¹Jᵀ(J W_q⁻¹Jᵀ + λ²I)⁻¹ with λ² = δ² tr(J W_q⁻¹Jᵀ)/r (δ relative to the
            RMS singular value of J W_q^{-1/2}); 0 (default): the paper's exact inverse.
    """

    rate_hz: float = 100.0
    kp: list[float] = field(default_factory=lambda: [200.0])
    kd: list[float] = field(default_factory=lambda: [28.0])
    kp_orientation: list[float] | None = None
    kd_orientation: list[float] | None = None
    w_q: list[float] | None = None
    w_a: list[float] | None = None
    solver: str = "daqp"
    avoidance_form: str = "paper"
    manipulability: ManipulabilitySettings = field(default_factory=ManipulabilitySettings)
    interference: InterferenceSettings = field(default_factory=InterferenceSettings)
    joint_limits: JointLimitSettings = field(default_factory=JointLimitSettings)
    null_space: NullSpaceSettings = field(default_factory=NullSpaceSettings)
    pseudoinverse_damping: float = 0.0

    @property
    def period(self) -> float:
        """T_s [s]."""
        return 1.0 / self.rate_hz

    def problems(self) -> Problems:
        out: Problems = []
        reason = positive(self.rate_hz, MAX_RATE_HZ)
        if reason:
            out.append(("rate_hz", reason))
        for name, low_is_zero in (
            ("kp", False),
            ("kd", True),
            ("kp_orientation", False),
            ("kd_orientation", True),
        ):
            values = getattr(self, name)
            if values is None and name.endswith("orientation"):
                continue
            reason = finite_list(values, None, 0.0, _GAIN_MAX)
            if reason is None and not values:
                reason = "must have at least one entry"
            if reason is None and not low_is_zero and min(values) <= 0.0:
                reason = f"must be positive, got {describe(values)}"
            if reason:
                out.append((name, reason))
        for name in ("w_q", "w_a"):
            values = getattr(self, name)
            if values is not None:
                reason = finite_list(values, None, 0.0, _GAIN_MAX)
                if reason is None and (not values or min(values) <= 0.0):
                    reason = f"must be positive weights, got {describe(values)}"
                if reason:
                    out.append((name, reason))
        for name, names in (("solver", SOLVERS), ("avoidance_form", AVOIDANCE_FORMS)):
            reason = one_of(getattr(self, name), names, name.replace("_", " "))
            if reason:
                out.append((name, reason))
        reason = finite(self.pseudoinverse_damping, 0.0, 1e3)
        if reason:
            out.append(("pseudoinverse_damping", reason))
        for section in ("manipulability", "interference", "joint_limits", "null_space"):
            out += [(f"{section}.{f}", r) for f, r in getattr(self, section).problems()]
        return out
