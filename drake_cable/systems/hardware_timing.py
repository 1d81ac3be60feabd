"""The timing records of a hardware run: when each command was sent and acknowledged, how long
it took to compute, and how far each tick overran its period (deadline misses)."""

from __future__ import annotations

import collections
from dataclasses import dataclass, field

import numpy as np

__all__ = ["HardwareTiming"]


@dataclass
class HardwareTiming:
    """Timing records of one run [s]: wall clock (``time.perf_counter()``) in real time, the
    diagram's time in lock-step.

    Attributes:
        send_times: time of every command sent (just before ``send()``), in order.
        send_done: time each ``send()`` returned.
        command_compute: wall time spent computing each command (forward dynamics, limits,
            message), from the start of the send event to the ``send()`` call.
        tick_starts: the diagram time of each command's tick t_k = (its send time − send_delay).
        latencies: per acknowledged command, send → arrival of the first status whose
            ``command_seq`` is at least that command's seq.
        anchor: the wall time at which the diagram's time 0 was (set by the run loop), or None.
    """

    send_times: list = field(default_factory=list)
    send_done: list = field(default_factory=list)
    command_compute: list = field(default_factory=list)
    tick_starts: list = field(default_factory=list)
    latencies: list = field(default_factory=list)
    unacknowledged: collections.deque = field(default_factory=collections.deque)
    anchor: float | None = None

    def clear(self) -> None:
        for records in (self.send_times, self.send_done, self.command_compute, self.tick_starts):
            records.clear()
        self.latencies.clear()
        self.unacknowledged.clear()
        self.anchor = None

    def acknowledge(self, command_seq: int, arrival: float) -> None:
        pending = self.unacknowledged
        while pending and pending[0][0] <= command_seq:
            self.latencies.append(arrival - pending.popleft()[1])

    def period_jitter(self, period: float) -> np.ndarray:
        """|actual interval between consecutive sends − period| [s]."""
        if len(self.send_times) < 2:
            return np.zeros(0)
        return np.abs(np.diff(np.asarray(self.send_times)) - period)

    def deadline_overruns(self, period: float) -> np.ndarray:
        """Per command: how far its ``send()`` ended after its tick's period ended [s] (positive:
        a deadline miss), against :attr:`anchor`; empty without an anchor."""
        if self.anchor is None or not self.send_done:
            return np.zeros(0)
        k = min(len(self.send_done), len(self.tick_starts))
        ends = self.anchor + np.asarray(self.tick_starts[:k]) + period
        return np.asarray(self.send_done[:k]) - ends
