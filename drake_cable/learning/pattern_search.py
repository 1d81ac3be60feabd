"""Compass pattern search: the iterative-learning optimiser of TCST 2023 Algorithm 1.

Every iteration polls the centre θ_c and the 2d compass points θ_c ± δ e_j (each projected onto
the box [lower, upper]), always in the order

    [θ_c, θ_c + δ e_1, θ_c − δ e_1, θ_c + δ e_2, θ_c − δ e_2, ..., θ_c − δ e_d],

i.e. 2d + 1 rollouts per iteration. The centre is re-scored every iteration because the
rollout scores can be noisy (hardware) or normalised by a running minimum. With P_c the
centre's new score and (θ*, P*) the best compass point (ties: first):

* P* < ρ·P_c  →  the centre moves to θ* (δ unchanged);
* otherwise   →  δ ← δ/2 and the centre stays.

A centre that failed (P_c = inf) therefore accepts the best finite compass point. The run ends
after ``max_iterations`` iterations or when δ < ``step_tolerance``.

For the paper's SpiderArm (TCST 2023 §VI) d = 14, θ0 = [0]*12 + [ln 1e-6, ln 1e-2], δ = 1 and 15
iterations: 29 rollouts per iteration, 435 in all.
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

__all__ = ["PatternSearch"]


class PatternSearch(Optimizer):
    """Compass pattern search with step halving (TCST 2023 Algorithm 1).

    Args:
        theta0: the initial centre θ0, shape (d,), inside the bounds. Units are those of the
            tuned parameters (the paper tunes log-weights, so δ is then a factor e^δ).
        step: the initial poll step δ > 0 (same units as θ).
        lower: per-coordinate lower bounds, shape (d,), entries may be −inf; None = unbounded.
        upper: per-coordinate upper bounds, shape (d,), entries may be +inf; None = unbounded.
        max_iterations: the maximum number of iterations (each 2d + 1 rollouts), >= 1.
        rho: the acceptance factor ρ ∈ (0, 1]: a compass point replaces the centre when its
            score is < ρ × the centre's score (1 = any strict improvement; ρ < 1 demands a
            relative decrease and assumes non-negative scores).
        step_tolerance: stop once δ < step_tolerance (>= 0; 0 = stop only on ``max_iterations``).

    Raises:
        ValueError: a bad argument (the message names it).
    """

    kind = "pattern_search"

    def __init__(
        self,
        theta0: Any,
        step: float = 1.0,
        lower: Any = None,
        upper: Any = None,
        max_iterations: int = 15,
        rho: float = 1.0,
        step_tolerance: float = 1e-2,
    ):
        theta = check_vector("theta0", theta0)
        super().__init__(theta.size)
        self._lower, self._upper = check_bounds(lower, upper, self.dimension)
        outside = np.flatnonzero((theta < self._lower) | (theta > self._upper))
        if outside.size:
            j = int(outside[0])
            raise ValueError(
                f"theta0: theta0[{j}] = {theta[j]} is outside the bounds [{self._lower[j]}, {self._upper[j]}]"
            )
        self._initial_step = check_real("step", step, low=0.0, open_low=True)
        self._max_iterations = check_int("max_iterations", max_iterations, low=1)
        self._rho = check_real("rho", rho, low=0.0, high=1.0, open_low=True)
        self._step_tolerance = check_real("step_tolerance", step_tolerance, low=0.0)
        if self._initial_step < self._step_tolerance:
            raise ValueError(f"step: {self._initial_step} is below step_tolerance = {self._step_tolerance}")
        self._theta0 = theta
        self._step = self._initial_step
        self._center = theta.copy()
        self._center_score = math.inf
        self._history: list[dict[str, Any]] = []

    # ----------------------------------------------------------------------------- read-only state

    @property
    def step(self) -> float:
        """The current poll step δ."""
        return self._step

    @property
    def center(self) -> np.ndarray:
        """The current centre θ_c (a copy)."""
        return self._center.copy()

    @property
    def center_score(self) -> float:
        """The current centre's score when it was last evaluated (inf before the first tell)."""
        return self._center_score

    @property
    def lower(self) -> np.ndarray:
        """The lower bounds (a copy; −inf where unbounded)."""
        return self._lower.copy()

    @property
    def upper(self) -> np.ndarray:
        """The upper bounds (a copy; +inf where unbounded)."""
        return self._upper.copy()

    @property
    def history(self) -> list[dict[str, Any]]:
        """One JSON-friendly dict per completed iteration.

        Keys: ``iteration`` (1-based), ``center`` (the polled centre), ``center_score`` (its
        score), ``step`` (the δ of that poll), ``accepted`` (whether the centre moved),
        ``best_score`` (the global best after that iteration).
        """
        return [dict(entry, center=list(entry["center"])) for entry in self._history]

    @property
    def done(self) -> bool:
        """True after ``max_iterations`` iterations or once δ < ``step_tolerance``."""
        return self._iteration >= self._max_iterations or self._step < self._step_tolerance

    @property
    def evaluations_per_iteration(self) -> int:
        """2d + 1: the centre and the 2d compass points."""
        return 2 * self.dimension + 1

    # ----------------------------------------------------------------------------- ask / tell

    def _candidates(self) -> list[np.ndarray]:
        points = [self._center.copy()]
        for j in range(self.dimension):
            for offset in (self._step, -self._step):
                point = self._center.copy()
                point[j] = self._center[j] + offset
                points.append(np.clip(point, self._lower, self._upper))
        return points

    def _tell(self, candidates: list[np.ndarray], scores: np.ndarray) -> None:
        for point, score in zip(candidates, scores):  # global best over all evaluations, ties: earliest
            if self._best_theta is None or score < self._best_score:
                self._best_theta, self._best_score = point.copy(), float(score)

        center_score = float(scores[0])
        k = int(np.argmin(scores[1:]))  # the best compass point, ties: first
        # rho * inf = inf, so a failed centre accepts any finite compass point and never an inf one.
        accepted = bool(scores[1 + k] < self._rho * center_score)
        self._iteration += 1
        self._history.append(
            {
                "iteration": self._iteration,
                "center": self._center.tolist(),
                "center_score": center_score,
                "step": self._step,
                "accepted": accepted,
                "best_score": self._best_score,
            }
        )
        if accepted:
            self._center, self._center_score = candidates[1 + k].copy(), float(scores[1 + k])
        else:
            self._center_score = center_score
            self._step = self._step / 2.0

    # ----------------------------------------------------------------------------- persistence

    def state_dict(self) -> dict:
        state = self._base_state()
        state.update(
            theta0=self._theta0.tolist(),
            initial_step=self._initial_step,
            lower=self._lower.tolist(),
            upper=self._upper.tolist(),
            max_iterations=self._max_iterations,
            rho=self._rho,
            step_tolerance=self._step_tolerance,
            step=self._step,
            center=self._center.tolist(),
            center_score=self._center_score,
            history=self.history,
        )
        return state

    @classmethod
    def from_state_dict(cls, state: dict) -> PatternSearch:
        check_state_kind(state, cls.kind)
        try:
            search = cls(
                state["theta0"],
                step=state["initial_step"],
                lower=state["lower"],
                upper=state["upper"],
                max_iterations=state["max_iterations"],
                rho=state["rho"],
                step_tolerance=state["step_tolerance"],
            )
            search._restore_base_state(state)
            search._step = check_real("state.step", state["step"], low=0.0, open_low=True)
            search._center = check_vector("state.center", state["center"], search.dimension)
            search._center_score = float(state["center_score"])
            search._history = [dict(entry, center=list(entry["center"])) for entry in state["history"]]
        except KeyError as err:
            raise ValueError(f"state: missing key {err}") from None
        return search
