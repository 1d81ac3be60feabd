"""The real-time clock of :class:`~drake_cable.emulator.arm.ArmEmulator`: serving the link with
the arm's time following the wall clock, the physics simulated ahead in bursts (see the
``ArmEmulator`` module docstring, "Two clocks").

:class:`RealTimeServing` is a part of ``ArmEmulator`` (its base class), split off to keep each
file about one thing; the lock-step clock is in ``ArmEmulator`` itself.
"""

from __future__ import annotations

import math
import threading
import time

from drake_cable.emulator.stats import EmulatorStats
from drake_cable.realtime import quiet_gc

__all__ = ["RealTimeServing"]

#: [s] command polling of links without a file descriptor or event
POLL_PERIOD = 0.001
#: [s] largest lag of the simulation behind the wall clock before the clock slips
MAX_LAG = 0.01


class RealTimeServing:
    """Real-time serving of the emulated arm (see the module docstring)."""

    def serve(self, duration: float | None = None, *, stop_fds: tuple = ()) -> EmulatorStats:
        """Emulate in the calling thread, in real time, until :meth:`stop`, ``duration`` [s], or
        one of ``stop_fds`` becomes readable (e.g. a parent's lifeline).

        The loop wakes at each status time and when a command arrives; it then simulates up to the
        current time (whole steps), applies the newest command and sends the status that is due.
        The cyclic garbage collector runs only young collections, once a second.
        """
        with quiet_gc():
            return self._serve(duration, tuple(stop_fds))

    def _simulate_ahead(self, k_now: int) -> None:
        """Real time: make sure the state of step ``k_now`` is known; when it is not (the steps
        simulated ahead are used up, or a command changed the current one), simulate ahead in one
        burst under the current command, up to k_now + horizon. Forget the steps before k_now."""
        physics, future = self.physics, self._future
        if k_now in future and (future[k_now][0].command is physics.command) and len(future) > 1:
            for step in [s for s in future if s < k_now]:
                del future[step]
            return
        if k_now in future:
            physics.restore(future[k_now][0]) if physics.steps != k_now else None
        else:
            last = max(future) if future else None
            if last is not None and last <= k_now:
                physics.restore(future[last][0])
            while physics.steps < k_now:
                physics.step()
        future.clear()
        future[k_now] = (physics.state(), physics.sample())
        while physics.steps < k_now + self._horizon:
            physics.step()
            future[physics.steps] = (physics.state(), physics.sample())

    def _serve(self, duration: float | None, stop_fds: tuple) -> EmulatorStats:
        period = self._status_period
        h = self.physics.h
        self._stop.clear()
        t0 = time.monotonic()
        wall0, cpu0 = t0, time.thread_time()
        next_status = 0.0
        next_gc = t0 + 1.0
        stats = self.stats
        stats.clock = "real time"
        late = stats._wake_late
        self._future = {}
        try:
            while not self._stop.is_set():
                now = time.monotonic() - t0
                if duration is not None and now >= duration:
                    break
                if time.monotonic() >= next_gc:  # a young collection takes well under a millisecond
                    quiet_gc.young()
                    next_gc += 1.0
                behind = now - (max(self._future) * h if self._future else self.physics.time)
                stats.lag_max = max(stats.lag_max, behind)
                if behind > MAX_LAG:
                    t0 += behind - MAX_LAG
                    stats.time_slipped += behind - MAX_LAG
                    now -= behind - MAX_LAG
                self._k_now = k_now = math.floor(now / h + 1e-9)
                self._simulate_ahead(k_now)
                self._poll_commands(now)  # a new command: the steps ahead of k_now are redone
                self._simulate_ahead(k_now)
                if now >= next_status:
                    late.append(now - next_status)
                    self._status_tick(now)
                    next_status += period
                    if next_status <= now:  # fell behind: skip the missed samples
                        next_status = now + period
                self._flush_delayed(now)
                # Sleep until the next status; a command wakes the loop early (file descriptor or
                # the in-process link's event), other links are polled every millisecond.
                wake = next_status
                if self._fd is None and self._incoming is None:
                    wake = min(wake, now + POLL_PERIOD)
                if self._delayed:
                    wake = min(wake, self._delayed[0][0])
                timeout = max(0.0, wake - (time.monotonic() - t0))
                if self._wait(timeout, stop_fds):  # also when behind: the stop fds are always seen
                    break
                stats.served = time.monotonic() - wall0
                stats.cpu_time = time.thread_time() - cpu0
        finally:
            if self._future and self._k_now in self._future:  # the arm is where the clock is
                self.physics.restore(self._future[self._k_now][0])
            self._future = None
        stats.served = time.monotonic() - wall0
        stats.cpu_time = time.thread_time() - cpu0
        stats.finish()
        return stats

    def start(self):
        """Run :meth:`serve` in a daemon thread of this process; returns self."""
        if self._thread is not None and self._thread.is_alive():
            raise RuntimeError("the emulator is already running")
        self._thread = threading.Thread(target=self.serve, name="drake-cable-arm-emulator", daemon=True)
        self._thread.start()
        return self

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()
