"""`TrajectorySource`: a reference trajectory as a Drake LeafSystem (output ``reference``)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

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
        self._memo: dict[float, np.ndarray] = {}
        self.DeclareVectorOutputPort(
            "reference",
            BasicVector(3 * trajectory.dimension),
            self._calc_reference,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _calc_reference(self, context, output) -> None:
        # The reference is a pure function of time, sampled at the same control ticks in
        # every run: memoise it (repeated rollouts of one diagram then pay nothing).
        t = context.get_time()
        value = self._memo.get(t)
        if value is None:
            value = np.concatenate(self.trajectory.evaluate(t))
            if len(self._memo) < 1_000_000:
                self._memo[t] = value
        output.SetFromVector(value)
