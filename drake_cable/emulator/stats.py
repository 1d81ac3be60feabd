"""The counters of an emulated arm's run (:class:`EmulatorStats`)."""

from __future__ import annotations

import collections
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["EmulatorStats"]


@dataclass
class EmulatorStats:
    """Counters of an emulator run.

    ``wake_late_*``: how late the real-time loop woke after a status was due [s] (the scheduler's
    latency plus the loop's own work), ``status_rate_hz``: statuses sent per second while
    commands came (from the first command applied to the last; before a controller is there a
    pty may not take them), else per second of serving.
    """

    statuses_sent: int = 0
    statuses_dropped: int = 0
    statuses_corrupted: int = 0
    statuses_unsent: int = 0  # the link refused the bytes (e.g. nobody reading a pty)
    commands_applied: int = 0
    commands_rejected: int = 0  # stale seq or wrong sizes
    hold_commands: int = 0
    watchdog_holds: int = 0  # the arm's own command timeout fired
    max_stretch: float = 0.0  # max |l(q) − l_w| seen at the status samples [m]
    max_tension: float = 0.0  # [N]
    lag_max: float = 0.0  # largest lag of the simulation behind the wall clock [s]
    time_slipped: float = 0.0  # wall-clock time the arm's clock skipped because it lagged [s]
    served: float = 0.0  # wall-clock time spent serving [s]
    cpu_time: float = 0.0  # CPU time of the serving thread [s]
    status_rate_hz: float = 0.0
    wake_late_p50: float | None = None
    wake_late_p99: float | None = None
    clock: str = "real time"  # or "lock-step"
    priority: str = "normal"
    link_error: str = ""
    _commanded: list = field(default_factory=lambda: [None, None], repr=False)  # (t, sent) first, last
    _wake_late: collections.deque = field(
        default_factory=lambda: collections.deque(maxlen=100_000), repr=False
    )

    def finish(self) -> None:
        """Fill in the derived figures (rate, wake-up percentiles)."""
        first, last = self._commanded
        if first is not None and last is not None and last[0] > first[0]:
            self.status_rate_hz = (last[1] - first[1]) / (last[0] - first[0])
        elif self.served > 0:
            self.status_rate_hz = self.statuses_sent / self.served
        if self._wake_late:
            late = np.asarray(self._wake_late)
            self.wake_late_p50 = float(np.percentile(late, 50))
            self.wake_late_p99 = float(np.percentile(late, 99))

    def as_dict(self) -> dict:
        """Plain data (JSON-ready), without the raw wake-up records."""
        out = asdict(self)
        out.pop("_wake_late", None)
        out.pop("_commanded", None)
        return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in out.items()}
