"""The optimisers by name: build one from a scenario's ILC settings (:func:`make_optimizer`) or
rebuild one from its saved state (:func:`optimizer_from_state`)."""

from __future__ import annotations

import numpy as np

from drake_cable.config.learning import ILCSettings
from drake_cable.errors import ScenarioError
from drake_cable.learning.optimizer import Optimizer
from drake_cable.learning.particle_swarm import ParticleSwarm
from drake_cable.learning.pattern_search import PatternSearch

__all__ = ["OPTIMIZER_CLASSES", "make_optimizer", "optimizer_from_state"]

#: The optimiser class of each ``state["kind"]`` / ``ilc.optimizer``.
OPTIMIZER_CLASSES: dict[str, type[Optimizer]] = {cls.kind: cls for cls in (PatternSearch, ParticleSwarm)}


def make_optimizer(
    settings: ILCSettings, theta0: np.ndarray, lower, upper, iterations: int | None = None
) -> Optimizer:
    """The optimiser of ``settings`` started at θ₀ (clipped to the box [lower, upper]);
    ``iterations`` overrides the settings' count (the preliminary runs)."""
    if settings.optimizer == "pattern_search":
        ps = settings.pattern_search
        return PatternSearch(
            np.clip(theta0, lower, upper),
            step=ps.step,
            lower=lower,
            upper=upper,
            max_iterations=iterations or ps.iterations,
            rho=ps.rho,
            step_tolerance=ps.step_tolerance,
        )
    if settings.optimizer == "particle_swarm":
        pso = settings.particle_swarm
        return ParticleSwarm(
            lower,
            upper,
            particles=pso.particles,
            iterations=iterations or pso.iterations,
            inertia=pso.inertia,
            phi_p=pso.phi_p,
            phi_g=pso.phi_g,
            seed=pso.seed,
            inertia_final=pso.inertia_final,
            initial=np.clip(theta0, lower, upper) if pso.include_theta0 else None,
        )
    raise ScenarioError(
        f"ilc.optimizer: unknown optimizer {settings.optimizer!r} (pattern_search, particle_swarm)"
    )


def optimizer_from_state(state: dict) -> Optimizer:
    """Rebuild a :class:`PatternSearch` or :class:`ParticleSwarm` from its ``state_dict()``.

    Dispatches on ``state["kind"]`` (``"pattern_search"`` or ``"particle_swarm"``).
    """
    kind = state.get("kind") if isinstance(state, dict) else None
    if kind not in OPTIMIZER_CLASSES:
        raise ValueError(f"state.kind: expected one of {sorted(OPTIMIZER_CLASSES)}, got {kind!r}")
    return OPTIMIZER_CLASSES[kind].from_state_dict(state)
