"""Operating-system help for real-time loops: CPU pinning, real-time scheduling priority and a
quiet garbage collector, each best effort and each saying what it got.

A control loop (and the arm emulator, which plays another computer) misses deadlines on a busy
machine mainly because the scheduler lets other processes run first: a process woken from
``select``/``sleep`` may wait milliseconds for a CPU. Where the OS grants it (Linux, root or
``CAP_SYS_NICE``, or an ``rtprio`` limit in /etc/security/limits.conf), ``SCHED_FIFO`` makes the
woken thread run at once; where it does not, a lower nice value is tried, and else nothing
changes (the loop then runs at normal priority and the summary says so). The loops sleep between
events, so a real-time priority cannot starve the machine; Linux also caps real-time threads at
95 % of a CPU by default (``/proc/sys/kernel/sched_rt_runtime_us``).

Everything here changes only the calling thread (Linux: threads have their own policy, nice
value and affinity; new threads inherit them) and can be undone with :func:`restore`.
"""

from __future__ import annotations

import gc
import os
from dataclasses import dataclass

__all__ = ["LoopPriority", "available_cpus", "elevate", "pin_to_cpu", "quiet_gc", "restore"]

#: SCHED_FIFO priority of the control loop and of the emulated arm (1 … 99; modest, below
#: kernel threads such as interrupt handlers at 50).
FIFO_PRIORITY = 20
#: nice value tried when SCHED_FIFO is not granted (lower = more CPU).
NICE_VALUE = -10


@dataclass
class LoopPriority:
    """What :func:`elevate` got, and what to restore.

    Attributes:
        policy: ``"SCHED_FIFO <prio>"``, ``"nice <n>"`` or ``"normal"``.
        note: why a higher level was not granted ("" when SCHED_FIFO was).
        cpus: the CPU set the thread was pinned to (None: not pinned).
    """

    policy: str = "normal"
    note: str = ""
    cpus: set | None = None
    _previous_policy: tuple | None = None
    _previous_nice: int | None = None
    _previous_cpus: set | None = None


def available_cpus() -> list[int]:
    """The CPUs this process may run on (all of them where affinity is not supported)."""
    if hasattr(os, "sched_getaffinity"):
        return sorted(os.sched_getaffinity(0))
    return list(range(os.cpu_count() or 1))


def pin_to_cpu(cpu: int, priority: LoopPriority | None = None) -> LoopPriority:
    """Pin the calling thread to ``cpu`` (Linux; ignored elsewhere)."""
    priority = priority or LoopPriority()
    if not hasattr(os, "sched_setaffinity"):
        return priority
    try:
        priority._previous_cpus = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {cpu})
        priority.cpus = {cpu}
    except OSError:
        priority._previous_cpus = None
    return priority


def elevate(priority: LoopPriority | None = None, *, fifo: int = FIFO_PRIORITY) -> LoopPriority:
    """Raise the calling thread's scheduling priority as far as the OS allows (module docstring)."""
    priority = priority or LoopPriority()
    if hasattr(os, "sched_setscheduler"):
        try:
            priority._previous_policy = (os.sched_getscheduler(0), os.sched_getparam(0).sched_priority)
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo))
            priority.policy = f"SCHED_FIFO {fifo}"
            priority.note = ""
            return priority
        except (OSError, AttributeError) as exc:
            priority._previous_policy = None
            priority.note = f"SCHED_FIFO not granted ({exc.strerror if isinstance(exc, OSError) else exc})"
    else:
        priority.note = "SCHED_FIFO not available on this OS"
    if hasattr(os, "getpriority"):
        try:
            old = os.getpriority(os.PRIO_PROCESS, 0)
            os.setpriority(os.PRIO_PROCESS, 0, NICE_VALUE)
            priority._previous_nice = old
            priority.policy = f"nice {NICE_VALUE}"
        except OSError as exc:
            priority.note += f"; nice {NICE_VALUE} not granted ({exc.strerror})"
    return priority


def restore(priority: LoopPriority | None) -> None:
    """Undo :func:`elevate` and :func:`pin_to_cpu` for the calling thread (best effort)."""
    if priority is None:
        return
    if priority._previous_policy is not None:
        policy, prio = priority._previous_policy
        try:
            os.sched_setscheduler(0, policy, os.sched_param(prio))
        except OSError:
            pass
        priority._previous_policy = None
    if priority._previous_nice is not None:
        try:
            os.setpriority(os.PRIO_PROCESS, 0, priority._previous_nice)
        except OSError:  # raising a nice value back may need privileges
            pass
        priority._previous_nice = None
    if priority._previous_cpus:
        try:
            os.sched_setaffinity(0, priority._previous_cpus)
        except OSError:
            pass
        priority._previous_cpus = None


class quiet_gc:
    """Context manager: the cyclic garbage collector off (a full collection can take tens of
    milliseconds); the caller may run young collections with :meth:`young` when it has time."""

    def __enter__(self):
        self._enabled = gc.isenabled()
        gc.collect()
        gc.disable()
        return self

    @staticmethod
    def young() -> None:
        gc.collect(0)

    def __exit__(self, *exc):
        if self._enabled:
            gc.enable()
        return False
