"""Settings of the iterative learning (a scenario's ``ilc`` section: optimiser, box, performance
P, executor) with their checks (TCST 2023 §VI; the values the paper leaves open are in
docs/choices.md)."""

import math
from dataclasses import dataclass, field

import numpy as np

from drake_cable.config.checks import Problems, finite, finite_list, integer, one_of, positive
from drake_cable.errors import ScenarioError

__all__ = [
    "EXECUTORS",
    "NORMALIZATIONS",
    "OPTIMIZERS",
    "ILCSettings",
    "ParticleSwarmSettings",
    "PatternSearchSettings",
    "PerformanceSettings",
]

OPTIMIZERS = ("pattern_search", "particle_swarm")
#: How P's parts are normalised (see :mod:`drake_cable.learning.performance`).
NORMALIZATIONS = ("baseline", "running_min", "separate")
#: How rollouts run (see :mod:`drake_cable.learning.executors`).
EXECUTORS = ("serial", "process", "dask")
_MAX_ITERATIONS = 10_000
_MAX_WORKERS = 1024


@dataclass
class PerformanceSettings:
    """Weights ρ_E, ρ_C, ρ_D (the paper: all 1; each ≥ 0) and the normalisation mode."""

    rho_e: float = 1.0
    rho_c: float = 1.0
    rho_d: float = 1.0
    normalization: str = "baseline"

    def problems(self) -> Problems:
        out: Problems = []
        for name in ("rho_e", "rho_c", "rho_d"):
            reason = finite(getattr(self, name), 0.0, 1e6)
            if reason:
                out.append((name, reason))
        reason = one_of(self.normalization, NORMALIZATIONS, "normalization")
        if reason:
            out.append(("normalization", reason))
        return out


@dataclass
class PatternSearchSettings:
    """Compass pattern search (Algorithm 1 with the ±δ poll and the centre re-scored:
    2(n+2)+1 rollouts per iteration). ``rho`` is ρ_ILC (accept if P* < ρ_ILC·P_centre)."""

    step: float = 1.0
    iterations: int = 15
    rho: float = 1.0
    step_tolerance: float = 1e-2

    def problems(self) -> Problems:
        out: Problems = []
        for name, reason in (
            ("step", positive(self.step, 1e3)),
            ("iterations", integer(self.iterations, 1, _MAX_ITERATIONS)),
            ("rho", positive(self.rho, 1e3)),
            ("step_tolerance", finite(self.step_tolerance, 0.0, 1e3)),
        ):
            if reason:
                out.append((name, reason))
        return out


@dataclass
class ParticleSwarmSettings:
    """Particle swarm (the paper's hardware ILC: 6 particles × 15 iterations, ω = 0.73,
    φ_p = φ_g = 1.5). ``iterations`` counts sweeps including the initial one."""

    particles: int = 6
    iterations: int = 15
    inertia: float = 0.73
    inertia_final: float | None = None
    phi_p: float = 1.5
    phi_g: float = 1.5
    seed: int = 0
    include_theta0: bool = False

    def problems(self) -> Problems:
        out: Problems = []
        for name, reason in (
            ("particles", integer(self.particles, 1, _MAX_ITERATIONS)),
            ("iterations", integer(self.iterations, 1, _MAX_ITERATIONS)),
            ("inertia", finite(self.inertia, 0.0, 10.0)),
            ("inertia_final", None if self.inertia_final is None else finite(self.inertia_final, 0.0, 10.0)),
            ("phi_p", finite(self.phi_p, 0.0, 100.0)),
            ("phi_g", finite(self.phi_g, 0.0, 100.0)),
            ("seed", integer(self.seed, 0, 2**32 - 1)),
        ):
            if reason:
                out.append((name, reason))
        return out


@dataclass
class ILCSettings:
    """Settings of the ILC outer loop.

    Attributes:
        optimizer: ``pattern_search`` or ``particle_swarm``.
        lower, upper: the box Θ of θ (n + 2 values each); default d ∈ [−5, 5],
            ln α ∈ [ln 1e-9, ln 1e2], ln β ∈ [ln 1e-6, ln 10].
        performance: weights ρ and the normalisation mode of P.
        pre_iterations: iterations of each preliminary run (normalisation ``separate``).
        executor, workers: how rollouts run (``serial``, ``process``, ``dask``; 1 … 1024 workers).
    """

    optimizer: str = "pattern_search"
    lower: list[float] | None = None
    upper: list[float] | None = None
    pattern_search: PatternSearchSettings = field(default_factory=PatternSearchSettings)
    particle_swarm: ParticleSwarmSettings = field(default_factory=ParticleSwarmSettings)
    performance: PerformanceSettings = field(default_factory=PerformanceSettings)
    pre_iterations: int = 5
    executor: str = "serial"
    workers: int = 1

    def problems(self) -> Problems:
        out: Problems = []
        reason = one_of(self.optimizer, OPTIMIZERS, "optimizer")
        if reason:
            out.append(("optimizer", reason))
        for name in ("lower", "upper"):
            values = getattr(self, name)
            if values is not None:
                reason = finite_list(values, None, -1e3, 1e3)
                if reason:
                    out.append((name, reason))
        if self.lower is not None and self.upper is not None and len(self.lower) == len(self.upper):
            if any(lo > up for lo, up in zip(self.lower, self.upper)):
                out.append(("lower", "exceeds ilc.upper"))
        reason = integer(self.pre_iterations, 0, _MAX_ITERATIONS)
        if reason:
            out.append(("pre_iterations", reason))
        reason = one_of(self.executor, EXECUTORS, "executor")
        if reason:
            out.append(("executor", reason))
        reason = integer(self.workers, 1, _MAX_WORKERS)
        if reason:
            out.append(("workers", reason))
        for section in ("pattern_search", "particle_swarm", "performance"):
            out += [(f"{section}.{f}", r) for f, r in getattr(self, section).problems()]
        return out

    def bounds(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of θ for a robot of n joints; raises ScenarioError naming the field."""
        lower = np.concatenate([np.full(n, -5.0), [math.log(1e-9), math.log(1e-6)]])
        upper = np.concatenate([np.full(n, 5.0), [math.log(1e2), math.log(10.0)]])
        if self.lower is not None:
            lower = np.asarray(self.lower, dtype=float)
        if self.upper is not None:
            upper = np.asarray(self.upper, dtype=float)
        if lower.shape != (n + 2,) or upper.shape != (n + 2,):
            raise ScenarioError(f"ilc.lower/ilc.upper: expected n + 2 = {n + 2} values each")
        if np.any(lower > upper):
            raise ScenarioError("ilc.lower: exceeds ilc.upper")
        return lower, upper
