"""One ILC rollout: reset the diagram, set θ, run the whole trajectory, return numbers.

A :class:`RolloutWorker` builds its scenario's diagram once and reuses it (reset in
microseconds); rollouts are deterministic functions of θ, so any executor gives the same
results bit for bit. Only plain numbers cross process boundaries (contexts and diagrams cannot
be pickled).
"""

from __future__ import annotations

import math
import time

import numpy as np

from drake_cable.learning.performance import performance_parts


class RolloutWorker:
    """Runs rollouts of one scenario (see the module docstring)."""

    def __init__(self, scenario):
        from drake_cable.diagram import build_diagram

        self.scenario = scenario
        self.built = build_diagram(scenario)
        self.robot = self.built.robot

    def run(self, theta, *, keep_trace: bool = False) -> dict:
        """The record of one rollout at θ: its performance parts and run summary.

        Never raises for a failing run: a failure is ``success = False`` with its reason (and
        any unexpected error is recorded the same way).
        """
        from drake_cable.runner import simulate

        theta = np.asarray(theta, dtype=float)
        t0 = time.perf_counter()
        try:
            result = simulate(self.built, theta)
        except Exception as exc:  # noqa: BLE001 - a rollout error must not stop the learning
            return {
                "theta": theta.tolist(),
                "success": False,
                "failure_reason": f"{type(exc).__name__}: {exc}",
                "failure_time": None,
                "parts": {"E": math.nan, "C": math.nan, "D": math.nan},
                "wall_time_s": time.perf_counter() - t0,
                "summary": {},
            }
        s = result.summary
        parts = performance_parts(result.trace, self.robot.m, self.robot.p)
        record = {
            "theta": theta.tolist(),
            "success": bool(s["success"]),
            "failure_reason": s["failure_reason"],
            "failure_time": s["failure_time"],
            "parts": parts,
            "wall_time_s": time.perf_counter() - t0,
            "summary": {
                key: s.get(key)
                for key in (
                    "rmse",
                    "max_tracking_error",
                    "mean_cable_force_norm",
                    "mean_direct_actuation_norm",
                    "min_manipulability",
                    "min_cable_link_distance",
                    "ticks",
                )
            },
        }
        if keep_trace:
            record["trace"] = result.trace
            record["full_summary"] = s
        return record
