"""Synchronous particle swarm optimisation (PSO) for the iterative-learning outer loop (TCST 2023 §VI).

The paper's BMArm hardware ILC tunes 6 parameters with 6 particles for 15 iterations
(90 rollouts), inertia ω = 0.73 and acceleration coefficients φ_p = φ_g = 1.5, inside the box
[−2, −2, −2, −2, ln 1e-7, ln 0.1] … [2, 2, 2, 2, ln 1e-5, ln 10].

One iteration is one sweep: every particle's position is scored, then the personal bests are
updated (with "<=", so an equal score moves a personal best to the newer point), then the global
best once for the whole sweep. The next positions are

    v ← ω v + φ_p r_p (p_best − x) + φ_g r_g (g_best − x),   v clipped to [−v_max, v_max],
    x ← x + v,                                                 x clipped to [lower, upper],

with r_p, r_g ~ U(0, 1) drawn per particle and coordinate (first the whole (particles, d)
array r_p, then r_g) and v_max = (upper − lower)/2.

All random numbers come from one ``np.random.Generator(np.random.PCG64(seed))`` whose state is
part of :meth:`ParticleSwarm.state_dict`, so a resumed run is bit-identical.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from drake_cable.learning.optimizer import (
    Optimizer,
    check_bounds,
    check_int,
    check_real,
    check_state_kind,
    check_vector,
)

__all__ = ["ParticleSwarm"]


class ParticleSwarm(Optimizer):
    """Synchronous, velocity-clamped particle swarm optimisation (TCST 2023 §VI).

    Args:
        lower: per-coordinate lower bounds, shape (d,), finite. Units are those of the tuned
            parameters (the paper tunes gains and log-weights).
        upper: per-coordinate upper bounds, shape (d,), finite, >= lower.
        particles: the swarm size (rollouts per iteration), >= 1.
        iterations: the number of sweeps, including the initial random one, >= 1
            (total rollouts = particles × iterations).
        inertia: the inertia weight ω >= 0 (of the first velocity update when ``inertia_final``
            is given).
        phi_p: the cognitive coefficient φ_p >= 0 (pull towards the particle's personal best).
        phi_g: the social coefficient φ_g >= 0 (pull towards the swarm's global best).
        seed: the non-negative integer seed of the PCG64 generator.
        inertia_final: if given (>= 0), ω changes linearly from ``inertia`` at the first velocity
            update to ``inertia_final`` at the last one (there are ``iterations − 1`` updates; with
            a single update ``inertia`` is used). None = constant ``inertia``.
        initial: an optional start point, shape (d,), inside the bounds, for particle 0 (e.g. the
            hand-tuned gains). The random draws are the same with or without it.

    Raises:
        ValueError: a bad argument (the message names it).
    """

    kind = "particle_swarm"

    def __init__(
        self,
        lower: Any,
        upper: Any,
        particles: int = 6,
        iterations: int = 15,
        inertia: float = 0.73,
        phi_p: float = 1.5,
        phi_g: float = 1.5,
        seed: int = 0,
        inertia_final: float | None = None,
        initial: Any = None,
    ):
        lo, hi = check_bounds(lower, upper, None, require_finite=True)
        super().__init__(lo.size)
        self._lower, self._upper = lo, hi
        self._v_max = (hi - lo) / 2.0
        self._particles = check_int("particles", particles, low=1)
        self._iterations = check_int("iterations", iterations, low=1)
        self._inertia = check_real("inertia", inertia, low=0.0)
        self._inertia_final = (
            None if inertia_final is None else check_real("inertia_final", inertia_final, low=0.0)
        )
        self._phi_p = check_real("phi_p", phi_p, low=0.0)
        self._phi_g = check_real("phi_g", phi_g, low=0.0)
        self._seed = check_int("seed", seed, low=0)
        self._initial = None
        if initial is not None:
            self._initial = check_vector("initial", initial, self.dimension)
            outside = np.flatnonzero((self._initial < lo) | (self._initial > hi))
            if outside.size:
                j = int(outside[0])
                raise ValueError(
                    f"initial: initial[{j}] = {self._initial[j]} is outside the bounds [{lo[j]}, {hi[j]}]"
                )

        self._rng = np.random.Generator(np.random.PCG64(self._seed))
        shape = (self._particles, self.dimension)
        self._positions = self._rng.uniform(lo, hi, size=shape)
        self._velocities = self._rng.uniform(-self._v_max, self._v_max, size=shape)
        if self._initial is not None:
            self._positions[0] = self._initial
        self._personal_best = self._positions.copy()
        self._personal_best_scores = np.full(self._particles, math.inf)
        self._history: list[dict[str, Any]] = []

    # ----------------------------------------------------------------------------- read-only state

    @property
    def positions(self) -> np.ndarray:
        """The current positions, shape (particles, d) (a copy): the next ask unless done."""
        return self._positions.copy()

    @property
    def velocities(self) -> np.ndarray:
        """The current velocities, shape (particles, d) (a copy)."""
        return self._velocities.copy()

    @property
    def personal_best(self) -> np.ndarray:
        """Each particle's best position so far, shape (particles, d) (its start while all its scores are inf)."""
        return self._personal_best.copy()

    @property
    def personal_best_scores(self) -> np.ndarray:
        """The scores of :attr:`personal_best`, shape (particles,) (inf where never finite)."""
        return self._personal_best_scores.copy()

    @property
    def v_max(self) -> np.ndarray:
        """The per-coordinate velocity limit (upper − lower)/2 (a copy)."""
        return self._v_max.copy()

    @property
    def lower(self) -> np.ndarray:
        """The lower bounds (a copy)."""
        return self._lower.copy()

    @property
    def upper(self) -> np.ndarray:
        """The upper bounds (a copy)."""
        return self._upper.copy()

    @property
    def history(self) -> list[dict[str, Any]]:
        """One JSON-friendly dict per completed iteration.

        Keys: ``iteration`` (1-based), ``best_score`` and ``best_theta`` (the global best after
        that sweep), ``inertia`` (the ω of the velocity update that followed the sweep; None after
        the last sweep, which is not followed by an update).
        """
        return [dict(entry, best_theta=list(entry["best_theta"])) for entry in self._history]

    @property
    def done(self) -> bool:
        """True after ``iterations`` sweeps."""
        return self._iteration >= self._iterations

    @property
    def evaluations_per_iteration(self) -> int:
        """The number of particles."""
        return self._particles

    def inertia_at(self, update: int) -> float:
        """The inertia ω of velocity update ``update`` (1 = the update after the first sweep).

        Constant ``inertia`` unless ``inertia_final`` is given; then linear from ``inertia`` at
        update 1 to exactly ``inertia_final`` at update ``iterations − 1``.
        """
        updates = self._iterations - 1
        if not 1 <= update <= updates:
            raise ValueError(f"update: must lie in [1, {updates}], got {update}")
        if self._inertia_final is None or updates == 1:
            return self._inertia
        t = (update - 1) / (updates - 1)
        return (1.0 - t) * self._inertia + t * self._inertia_final

    # ----------------------------------------------------------------------------- ask / tell

    def _candidates(self) -> list[np.ndarray]:
        return list(self._positions)

    def _tell(self, candidates: list[np.ndarray], scores: np.ndarray) -> None:
        # A failed (inf) score never becomes a personal best, so an always-failing particle keeps its start.
        improved = (scores < math.inf) & (scores <= self._personal_best_scores)
        self._personal_best[improved] = self._positions[improved]
        self._personal_best_scores[improved] = scores[improved]

        i = int(np.argmin(self._personal_best_scores))  # synchronous: once per sweep, ties: lowest index
        if self._best_theta is None or self._personal_best_scores[i] < self._best_score:
            self._best_theta = self._personal_best[i].copy()
            self._best_score = float(self._personal_best_scores[i])

        self._iteration += 1
        inertia = None if self.done else self.inertia_at(self._iteration)
        self._history.append(
            {
                "iteration": self._iteration,
                "best_score": self._best_score,
                "best_theta": self._best_theta.tolist(),
                "inertia": inertia,
            }
        )
        if inertia is not None:
            self._move(inertia)

    def _move(self, inertia: float) -> None:
        """One velocity and position update with inertia ω = ``inertia``."""
        shape = self._positions.shape
        r_p = self._rng.random(shape)
        r_g = self._rng.random(shape)
        x = self._positions
        v = (
            inertia * self._velocities
            + self._phi_p * r_p * (self._personal_best - x)
            + self._phi_g * r_g * (self._best_theta - x)
        )
        self._velocities = np.clip(v, -self._v_max, self._v_max)
        self._positions = np.clip(x + self._velocities, self._lower, self._upper)

    # ----------------------------------------------------------------------------- persistence

    def state_dict(self) -> dict:
        state = self._base_state()
        state.update(
            lower=self._lower.tolist(),
            upper=self._upper.tolist(),
            particles=self._particles,
            iterations=self._iterations,
            inertia=self._inertia,
            phi_p=self._phi_p,
            phi_g=self._phi_g,
            seed=self._seed,
            inertia_final=self._inertia_final,
            initial=None if self._initial is None else self._initial.tolist(),
            positions=self._positions.tolist(),
            velocities=self._velocities.tolist(),
            personal_best=self._personal_best.tolist(),
            personal_best_scores=self._personal_best_scores.tolist(),
            rng=self._rng.bit_generator.state,
            history=self.history,
        )
        return state

    @classmethod
    def from_state_dict(cls, state: dict) -> ParticleSwarm:
        check_state_kind(state, cls.kind)
        try:
            swarm = cls(
                state["lower"],
                state["upper"],
                particles=state["particles"],
                iterations=state["iterations"],
                inertia=state["inertia"],
                phi_p=state["phi_p"],
                phi_g=state["phi_g"],
                seed=state["seed"],
                inertia_final=state["inertia_final"],
                initial=state["initial"],
            )
            swarm._restore_base_state(state)
            shape = swarm._positions.shape
            for name in ("positions", "velocities", "personal_best"):
                array = np.array(state[name], dtype=float)
                if array.shape != shape:
                    raise ValueError(f"state.{name}: expected shape {shape}, got {array.shape}")
                setattr(swarm, f"_{name}", array)
            swarm._personal_best_scores = check_vector(
                "state.personal_best_scores", state["personal_best_scores"], swarm._particles, allow_inf=True
            )
            swarm._rng.bit_generator.state = state["rng"]
            swarm._history = [dict(entry, best_theta=list(entry["best_theta"])) for entry in state["history"]]
        except KeyError as err:
            raise ValueError(f"state: missing key {err}") from None
        return swarm
