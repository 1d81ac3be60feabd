"""One ILC rollout: reset the closed loop, set θ, run the whole trajectory, return numbers.

A :class:`RolloutWorker` builds its scenario's closed loop once and reuses it (reset in
microseconds); rollouts are deterministic functions of θ, so any executor gives the same
results bit for bit. Only plain data crosses process boundaries (contexts and diagrams cannot
be pickled; a scenario travels as YAML text, see :func:`drake_cable.scenario.scenario_to_yaml`).
"""

from __future__ import annotations

import time

import numpy as np

from drake_cable.closed_loop import build_closed_loop
from drake_cable.config.scenario import Scenario
from drake_cable.learning.performance import performance_parts
from drake_cable.learning.records import SUMMARY_KEYS, RolloutRecord
from drake_cable.run_loop import simulate
from drake_cable.scenario import scenario_from_yaml

__all__ = ["RolloutWorker"]


class RolloutWorker:
    """Runs rollouts of one scenario (a :class:`Scenario`, or its YAML text in a worker process)."""

    def __init__(self, scenario: Scenario | str):
        if isinstance(scenario, str):
            scenario = scenario_from_yaml(scenario)
        self.scenario = scenario
        self.built = build_closed_loop(scenario)
        self.robot = self.built.robot

    def run(self, theta, *, keep_trace: bool = False) -> RolloutRecord:
        """The record of one rollout at θ: its performance parts and run summary.

        Never raises for a failing run: a failure is ``success = False`` with its reason (and
        any unexpected error is recorded the same way).
        """
        theta = np.asarray(theta, dtype=float)
        t0 = time.perf_counter()
        try:
            result = simulate(self.built, theta)
        except Exception as exc:  # noqa: BLE001 - a rollout error must not stop the learning
            return RolloutRecord.failed(theta, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
        s = result.summary
        record = RolloutRecord(
            theta=theta.tolist(),
            success=bool(s["success"]),
            failure_reason=s["failure_reason"],
            failure_time=s["failure_time"],
            parts=performance_parts(result.trace, self.robot.m, self.robot.p),
            wall_time_s=time.perf_counter() - t0,
            summary={key: s.get(key) for key in SUMMARY_KEYS},
        )
        if keep_trace:
            record.trace = result.trace
            record.full_summary = s
        return record
