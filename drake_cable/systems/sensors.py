"""Simulated sensors: noisy cable lengths and joint encoders (the paper's simulation mode).

Both systems read the simulated plant's state and output, *without delay*, the measured
quantity at the current time plus seeded additive white Gaussian noise. The noise of sample
k = round(t / period) is a pure function of (seed, k)::

    np.random.default_rng([seed, k]).normal(0.0, sigma, size)

so a run is reproducible across context resets and independent of how often (or in which
order) the ports are evaluated; within one sample interval the noise is constant (it is
white across samples). ``period=None`` indexes samples at 1 ms. Sample times kP fall in the
middle of their rounding interval, so floating-point time jitter never changes k.

Inputs:
    ``plant_state``: [q; v] in **Drake order** (connect ``plant.get_state_output_port()``).
Outputs:
    :class:`CableLengthSensor` ``lengths``: (m,) l(q) + noise [m].
    :class:`JointEncoders` ``encoders``: the encoder coordinates (default the directly actuated
    ones, ``robot.actuated_coordinates``, model order) + noise, optionally quantised.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_cable.model.robot import CableRobot

DEFAULT_SAMPLE_PERIOD = 1e-3  # [s] noise sample spacing when no period is given


def sample_index(t: float, period: float) -> int:
    """The sample index k = round(t / period) whose noise applies at time t."""
    return int(round(t / period))


def sample_noise(seed: int, k: int, sigma: float, size: int) -> np.ndarray:
    """(size,) N(0, σ²) noise of sample k, a pure function of (seed, k, σ, size)."""
    if sigma == 0.0 or size == 0:
        return np.zeros(size)
    entropy = [seed, k] if k >= 0 else [seed, -k, 1]  # SeedSequence entropy must be ≥ 0
    return np.random.default_rng(entropy).normal(0.0, sigma, size)


def _check_noise_args(sigma: float, seed: int, period: float | None) -> tuple[float, int, float]:
    sigma = float(sigma)
    if not (np.isfinite(sigma) and sigma >= 0.0):
        raise ValueError(f"sigma must be finite and >= 0, got {sigma}")
    if int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    period = DEFAULT_SAMPLE_PERIOD if period is None else float(period)
    if not (np.isfinite(period) and period > 0.0):
        raise ValueError(f"period must be > 0, got {period}")
    return sigma, int(seed), period


class _NoisySensor(LeafSystem):
    """Shared machinery: state input, seeded noise cached per sample index."""

    def __init__(self, robot: CableRobot, sigma: float, seed: int, period: float | None):
        super().__init__()
        self.sigma, self.seed, self.period = _check_noise_args(sigma, seed, period)
        self._robot = robot
        self._nq = robot.plant.num_positions()
        self._state = self.DeclareVectorInputPort("plant_state", self._nq + robot.plant.num_velocities())
        self._noise_key: tuple | None = None
        self._noise = np.zeros(0)

    def noise(self, t: float, size: int) -> np.ndarray:
        """The noise at time t (pure function of seed and sample index)."""
        k = sample_index(t, self.period)
        key = (self.seed, k, self.sigma, size)
        if key != self._noise_key:  # a memo of the pure function, not state
            self._noise = sample_noise(self.seed, k, self.sigma, size)
            self._noise_key = key
        return self._noise

    def _q_model(self, context) -> np.ndarray:
        x = self._state.Eval(context)
        return self._robot.info.from_drake_q(np.asarray(x[: self._nq]))

    def _prerequisites(self):
        return {self.time_ticket(), self.input_port_ticket(self._state.get_index())}


class CableLengthSensor(_NoisySensor):
    """Cable lengths l(q) with additive white Gaussian noise (see the module docstring).

    Args:
        robot: the robot (its cable routing; the lengths are computed on a private context).
        sigma: noise standard deviation [m]. The default 0.1 mm (1e-4 m) is our choice: the
            paper adds white Gaussian noise to the lengths but gives no value. 0 gives the
            exact lengths.
        seed: non-negative integer seed.
        period: sample period of the noise [s] (None → 1 ms).
    """

    def __init__(self, robot: CableRobot, sigma: float = 1e-4, seed: int = 0, period: float | None = None):
        super().__init__(robot, sigma, seed, period)
        self._ctx = robot.plant.CreateDefaultContext()
        self._m = robot.m
        self.DeclareVectorOutputPort(
            "lengths", BasicVector(robot.m), self._calc, prerequisites_of_calc=self._prerequisites()
        )

    def _calc(self, context, output) -> None:
        x = self._state.Eval(context)
        self._robot.plant.SetPositions(self._ctx, x[: self._nq])
        lengths = self._robot.cables.evaluate(self._ctx, jacobian=False).lengths
        output.SetFromVector(lengths + self.noise(context.get_time(), self._m))


class JointEncoders(_NoisySensor):
    """Joint encoders on the directly actuated coordinates (see the module docstring).

    Args:
        robot: the robot.
        sigma: noise standard deviation [rad or m] (default 0: ideal encoders).
        seed: non-negative integer seed.
        period: sample period of the noise [s] (None → 1 ms).
        resolution: quantisation step [rad or m]; the (noisy) value is rounded to the nearest
            multiple. 0 disables quantisation.
        coordinates: model-order indices of the measured coordinates, in the order output;
            default ``robot.actuated_coordinates`` (what the estimator's ``encoders`` input
            expects with its default ``unknown``).
    """

    def __init__(
        self,
        robot: CableRobot,
        sigma: float = 0.0,
        seed: int = 1,
        period: float | None = None,
        resolution: float = 0.0,
        *,
        coordinates=None,
    ):
        super().__init__(robot, sigma, seed, period)
        self.resolution = float(resolution)
        if not (np.isfinite(self.resolution) and self.resolution >= 0.0):
            raise ValueError(f"resolution must be finite and >= 0, got {resolution}")
        coords = robot.actuated_coordinates if coordinates is None else coordinates
        self.coordinates = np.asarray(coords, dtype=int).reshape(-1)
        if self.coordinates.size and (self.coordinates.min() < 0 or self.coordinates.max() >= robot.n):
            raise ValueError(
                f"encoder coordinates must lie in [0, {robot.n}), got {self.coordinates.tolist()}"
            )
        self.DeclareVectorOutputPort(
            "encoders",
            BasicVector(len(self.coordinates)),
            self._calc,
            prerequisites_of_calc=self._prerequisites(),
        )

    def _calc(self, context, output) -> None:
        values = self._q_model(context)[self.coordinates] + self.noise(
            context.get_time(), len(self.coordinates)
        )
        if self.resolution > 0.0:
            values = np.round(values / self.resolution) * self.resolution
        output.SetFromVector(values)
