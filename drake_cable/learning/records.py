"""One rollout's record: the θ it ran, its outcome, the parts of P and its summary numbers, and,
once scored, where it stands in the learning (phase, iteration, index, P). Plain data: records
cross process boundaries (executors) and are stored in the checkpoint."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

__all__ = ["SUMMARY_KEYS", "RolloutRecord"]

#: The run-summary numbers a record keeps.
SUMMARY_KEYS = (
    "rmse",
    "max_tracking_error",
    "mean_cable_force_norm",
    "mean_direct_actuation_norm",
    "min_manipulability",
    "min_cable_link_distance",
    "ticks",
)


@dataclass
class RolloutRecord:
    """A rollout (see the module docstring).

    Attributes:
        theta: θ = [d, ln α, ln β] of the rollout.
        success, failure_reason, failure_time: its outcome (a failure never raises).
        parts: {"E": P_E, "C": P_C, "D": P_D} (NaN where undefined).
        wall_time_s: the rollout's wall time [s].
        summary: the run-summary numbers of :data:`SUMMARY_KEYS`.
        phase, iteration, index, P: where it stands once scored (phase "" before).
        trace, full_summary: the whole trace and summary, only when asked for (replays).
    """

    theta: list[float]
    success: bool
    failure_reason: str | None
    failure_time: float | None
    parts: dict[str, float]
    wall_time_s: float
    summary: dict = field(default_factory=dict)
    phase: str = ""
    iteration: int = 0
    index: int = 0
    P: float = math.nan
    trace: dict | None = None
    full_summary: dict | None = None

    @classmethod
    def failed(cls, theta, reason: str, wall_time_s: float = 0.0) -> RolloutRecord:
        """The record of a rollout that could not run (an error, a worker that did not start)."""
        return cls(
            theta=[float(x) for x in theta],
            success=False,
            failure_reason=reason,
            failure_time=None,
            parts={"E": math.nan, "C": math.nan, "D": math.nan},
            wall_time_s=wall_time_s,
        )

    def scored(self, *, phase: str, iteration: int, index: int, P: float) -> RolloutRecord:
        """A copy placed in the learning, without trace."""
        return RolloutRecord(
            theta=list(self.theta),
            success=self.success,
            failure_reason=self.failure_reason,
            failure_time=self.failure_time,
            parts=dict(self.parts),
            wall_time_s=self.wall_time_s,
            summary=dict(self.summary),
            phase=phase,
            iteration=iteration,
            index=index,
            P=P,
        )

    def to_dict(self) -> dict:
        """Plain data for the checkpoint (no trace)."""
        out = asdict(self)
        out.pop("trace")
        out.pop("full_summary")
        return out

    @classmethod
    def from_dict(cls, data: dict) -> RolloutRecord:
        """The inverse of :meth:`to_dict`; raises KeyError/TypeError/ValueError on malformed data."""
        return cls(
            theta=[float(x) for x in data["theta"]],
            success=bool(data["success"]),
            failure_reason=data["failure_reason"],
            failure_time=None if data["failure_time"] is None else float(data["failure_time"]),
            parts={k: float(v) for k, v in data["parts"].items()},
            wall_time_s=float(data["wall_time_s"]),
            summary=dict(data.get("summary") or {}),
            phase=str(data["phase"]),
            iteration=int(data["iteration"]),
            index=int(data["index"]),
            P=float(data["P"]),
        )
