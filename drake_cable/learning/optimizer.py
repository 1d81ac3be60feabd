"""The ask/tell interface of the derivative-free optimisers of the iterative-learning outer loop.

The iterative learning (TCST 2023 Algorithm 1, §VI) tunes a parameter vector θ (controller
gains, log-regularisation weights, ...) from whole rollouts: the optimiser proposes candidates
(:meth:`Optimizer.ask`), the caller runs one rollout per candidate and reports the scores
(:meth:`Optimizer.tell`). The optimiser never evaluates anything itself, so rollouts can run in
parallel, on hardware, or across process restarts (:meth:`Optimizer.state_dict`).

Score convention: lower is better; ``math.inf`` means "the rollout failed" and NaN is treated as
``math.inf``. A failed point is never preferred over a finite one.

Bad arguments raise :class:`ValueError` with a message naming the parameter.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import numpy as np

__all__ = ["Optimizer"]


class Optimizer(abc.ABC):
    """A derivative-free minimiser driven by ask/tell.

    One iteration is one :meth:`ask` (the candidates of the current iteration) followed by one
    :meth:`tell` (their scores, same order). :meth:`ask` may be called repeatedly; it returns
    the same candidates until :meth:`tell` is called.

    Attributes:
        kind: the ``"kind"`` tag written into :meth:`state_dict`.
        dimension: the number of parameters d (the length of every candidate).
    """

    kind: ClassVar[str]
    dimension: int

    def __init__(self, dimension: int):
        self.dimension = int(dimension)
        self._iteration = 0
        self._best_theta: np.ndarray | None = None
        self._best_score = math.inf

    # ----------------------------------------------------------------------------- ask / tell

    def ask(self) -> list[np.ndarray]:
        """The candidates of the current iteration (fresh copies, each of shape (dimension,)).

        Raises:
            RuntimeError: the optimiser is :attr:`done`.
        """
        if self.done:
            raise RuntimeError(
                f"{type(self).__name__} is done after {self._iteration} iterations; nothing to ask"
            )
        return [c.copy() for c in self._candidates()]

    def tell(self, candidates: Sequence[np.ndarray], scores: Sequence[float]) -> None:
        """Report the scores of the last :meth:`ask` and advance one iteration.

        Args:
            candidates: exactly the list returned by the last :meth:`ask`, same order.
            scores: one score per candidate (lower is better; ``math.inf`` = failed rollout,
                NaN is treated as ``math.inf``).

        Raises:
            ValueError: the candidates are not those of the last ask, or the scores are not one
                real number per candidate, or the optimiser is already done.
        """
        if self.done:
            raise ValueError(f"candidates: {type(self).__name__} is done, there is no pending ask to tell")
        expected = self._candidates()
        candidates = list(candidates)
        if len(candidates) != len(expected):
            raise ValueError(
                f"candidates: got {len(candidates)} candidates, the last ask returned {len(expected)}"
            )
        for i, (got, want) in enumerate(zip(candidates, expected)):
            got = np.asarray(got, dtype=float)
            if got.shape != want.shape or not np.array_equal(got, want):
                raise ValueError(f"candidates[{i}] is not candidate {i} of the last ask (order matters)")
        self._tell(expected, clean_scores(scores, len(expected)))

    def run(self, objective: Callable[[np.ndarray], float]) -> tuple[np.ndarray | None, float]:
        """Convenience loop: ask → evaluate ``objective`` on each candidate → tell, until done.

        Returns:
            (:attr:`best_theta`, :attr:`best_score`).
        """
        while not self.done:
            candidates = self.ask()
            self.tell(candidates, [objective(c) for c in candidates])
        return self.best_theta, self.best_score

    # ----------------------------------------------------------------------------- progress

    @property
    @abc.abstractmethod
    def done(self) -> bool:
        """True once the optimiser has finished (no further :meth:`ask`)."""

    @property
    def iteration(self) -> int:
        """The number of completed iterations (:meth:`tell` calls)."""
        return self._iteration

    @property
    def best_theta(self) -> np.ndarray | None:
        """The best evaluated point so far (lowest score; ties: earliest), None before any tell."""
        return None if self._best_theta is None else self._best_theta.copy()

    @property
    def best_score(self) -> float:
        """The score of :attr:`best_theta`; ``math.inf`` before any finite score."""
        return self._best_score

    @property
    @abc.abstractmethod
    def evaluations_per_iteration(self) -> int:
        """The number of candidates of every :meth:`ask`."""

    # ----------------------------------------------------------------------------- persistence

    @abc.abstractmethod
    def state_dict(self) -> dict:
        """Everything needed to continue the run, JSON-serialisable.

        Only lists, floats (``inf``/``-inf`` allowed), ints, str, bool and None; includes
        ``"kind"``. A run resumed with :meth:`from_state_dict` asks bitwise the same candidates as
        the uninterrupted run.
        """

    @classmethod
    @abc.abstractmethod
    def from_state_dict(cls, state: dict) -> Optimizer:
        """Rebuild an optimiser from :meth:`state_dict` (also after a JSON round trip)."""

    # ----------------------------------------------------------------------------- subclass hooks

    @abc.abstractmethod
    def _candidates(self) -> list[np.ndarray]:
        """The current iteration's candidates (internal arrays; :meth:`ask` copies them)."""

    @abc.abstractmethod
    def _tell(self, candidates: list[np.ndarray], scores: np.ndarray) -> None:
        """Advance one iteration given validated candidates and cleaned scores (NaN → inf)."""

    def _base_state(self) -> dict[str, Any]:
        """The state of this base class, for subclasses' :meth:`state_dict`."""
        return {
            "kind": self.kind,
            "dimension": self.dimension,
            "iteration": self._iteration,
            "best_theta": None if self._best_theta is None else self._best_theta.tolist(),
            "best_score": float(self._best_score),
        }

    def _restore_base_state(self, state: dict) -> None:
        """Inverse of :meth:`_base_state`."""
        self._iteration = int(state["iteration"])
        best = state["best_theta"]
        self._best_theta = None if best is None else check_vector("state.best_theta", best, self.dimension)
        self._best_score = float(state["best_score"])


# --------------------------------------------------------------------------------- validation helpers
# Shared by the optimiser implementations; every message names the offending parameter.


def check_state_kind(state: dict, kind: str) -> None:
    """Raise ValueError unless ``state`` is a state dict of the given kind."""
    if not isinstance(state, dict):
        raise ValueError(f"state: expected a dict, got {type(state).__name__}")
    if state.get("kind") != kind:
        raise ValueError(f"state.kind: expected {kind!r}, got {state.get('kind')!r}")


def check_vector(
    name: str, value: Any, dimension: int | None = None, *, allow_inf: bool = False
) -> np.ndarray:
    """``value`` as a 1-D float array (a copy), checked for length, NaN and (unless allowed) ±inf."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: expected a vector of real numbers ({err})") from None
    if array.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D vector, got shape {array.shape}")
    if dimension is not None and array.size != dimension:
        raise ValueError(f"{name}: expected length {dimension}, got {array.size}")
    if array.size == 0:
        raise ValueError(f"{name}: must not be empty")
    if np.any(np.isnan(array)):
        raise ValueError(f"{name}: contains NaN")
    if not allow_inf and not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: must be finite")
    return array


def check_bounds(
    lower: Any, upper: Any, dimension: int | None, *, require_finite: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Per-coordinate box bounds as float arrays; None means unbounded (−inf / +inf).

    Raises ValueError for a wrong length, NaN, lower > upper, or (if ``require_finite``) ±inf.
    """
    if require_finite and (lower is None or upper is None):
        raise ValueError(f"{'lower' if lower is None else 'upper'}: finite bounds are required, got None")
    if dimension is None:  # the bounds fix the dimension
        dimension = check_vector("lower", lower, allow_inf=True).size
    lo = (
        np.full(dimension, -math.inf)
        if lower is None
        else check_vector("lower", lower, dimension, allow_inf=True)
    )
    hi = (
        np.full(dimension, math.inf)
        if upper is None
        else check_vector("upper", upper, dimension, allow_inf=True)
    )
    if require_finite:
        for name, bound in (("lower", lo), ("upper", hi)):
            if not np.all(np.isfinite(bound)):
                raise ValueError(f"{name}: finite bounds are required, got {bound.tolist()}")
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"lower: lower[{j}] = {lo[j]} is greater than upper[{j}] = {hi[j]}")
    return lo, hi


def check_real(
    name: str, value: Any, *, low: float = -math.inf, high: float = math.inf, open_low: bool = False
) -> float:
    """``value`` as a finite float in [low, high] (or (low, high] if ``open_low``)."""
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a real number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a real number, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}: must be finite, got {number}")
    if number < low or number > high or (open_low and number == low):
        interval = f"{'(' if open_low else '['}{low}, {high}]"
        raise ValueError(f"{name}: must lie in {interval}, got {number}")
    return number


def check_int(name: str, value: Any, *, low: int) -> int:
    """``value`` as an int >= low (bools and non-integral floats are rejected)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    if value < low:
        raise ValueError(f"{name}: must be >= {low}, got {value}")
    return int(value)


def clean_scores(scores: Sequence[float], count: int) -> np.ndarray:
    """Scores as a float array of length ``count`` with NaN replaced by +inf."""
    scores = list(scores)
    if len(scores) != count:
        raise ValueError(f"scores: got {len(scores)} scores for {count} candidates")
    cleaned = np.empty(count)
    for i, score in enumerate(scores):
        if isinstance(score, bool):
            raise ValueError(f"scores[{i}]: expected a real number, got {score!r}")
        try:
            cleaned[i] = float(score)
        except (TypeError, ValueError):
            raise ValueError(f"scores[{i}]: expected a real number, got {score!r}") from None
    cleaned[np.isnan(cleaned)] = math.inf
    return cleaned
