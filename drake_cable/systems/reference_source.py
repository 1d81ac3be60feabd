"""A reference trajectory as a Drake system: :class:`TrajectorySource` (a LeafSystem, any
time) and :func:`sampled_reference` (Drake's own source of the samples at the control ticks,
what the closed loop uses: the controller and the loggers read the reference only at ticks,
and a C++ source costs no Python call per tick).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import TrajectorySource as _DrakeTrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_cable.errors import TrajectoryError
from drake_cable.trajectories.base import Trajectory


class TrajectorySource(LeafSystem):
    """Output port ``"reference"`` (size 3*dimension) = [x_d; ẋ_d; ẍ_d] at the context time.

    The output depends on time only, so it is cached until the time changes.
    """

    def __init__(self, trajectory: Trajectory):
        super().__init__()
        if not isinstance(trajectory, Trajectory):
            raise TrajectoryError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
        self.trajectory = trajectory
        self.DeclareVectorOutputPort(
            "reference",
            BasicVector(3 * trajectory.dimension),
            self._calc_reference,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _calc_reference(self, context, output) -> None:
        output.SetFromVector(np.concatenate(self.trajectory.evaluate(context.get_time())))


def sampled_reference(trajectory: Trajectory, period: float, ticks: int):
    """Drake's ``TrajectorySource`` of a zero-order hold of [x_d; ẋ_d; ẍ_d] sampled at the
    control ticks t_k = k·period [s], k = 0 … ``ticks`` (and one more break after the last).

    At every t_k it outputs exactly ``TrajectorySource(trajectory)``'s value (the samples are
    that evaluation at the same times: Drake's periodic ticks are k·period to the last bit);
    between ticks it holds the last tick's sample, so it is only for systems that read the
    reference at the ticks. Evaluating all samples here moves the trajectory's cost from the
    first run to the build."""
    if not isinstance(trajectory, Trajectory):
        raise TrajectoryError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
    if not (period > 0.0 and ticks >= 0):
        raise ValueError(f"sampled_reference: period must be > 0 and ticks >= 0, got {period}, {ticks}")
    times = np.arange(ticks + 2) * period
    samples = np.array([np.concatenate(trajectory.evaluate(float(t))) for t in times])
    return _DrakeTrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, samples.T))
