"""The OS helpers of real-time loops: pinning, priority, the quiet garbage collector — each best
effort, each undone by ``restore``."""

import gc
import os
import threading

from drake_cable.realtime import LoopPriority, available_cpus, elevate, pin_to_cpu, quiet_gc, restore


def in_thread(body):
    """Run ``body`` in a fresh thread (its scheduling settings are its own) and return its result."""
    out = {}
    thread = threading.Thread(target=lambda: out.setdefault("r", body()))
    thread.start()
    thread.join()
    return out["r"]


def test_pin_and_restore():
    def body():
        before = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
        cpu = available_cpus()[-1]
        priority = pin_to_cpu(cpu)
        pinned = os.sched_getaffinity(0) if before is not None else None
        restore(priority)
        after = os.sched_getaffinity(0) if before is not None else None
        return before, pinned, after, cpu

    before, pinned, after, cpu = in_thread(body)
    if before is not None:  # Linux
        assert pinned == {cpu} and after == before


def test_elevate_says_what_it_got_and_restores():
    def body():
        nice_before = os.getpriority(os.PRIO_PROCESS, 0)
        policy_before = os.sched_getscheduler(0) if hasattr(os, "sched_getscheduler") else None
        priority = elevate()
        got = priority.policy, priority.note
        if hasattr(os, "sched_getscheduler") and priority.policy.startswith("SCHED_FIFO"):
            assert os.sched_getscheduler(0) == os.SCHED_FIFO
        restore(priority)
        policy_after = os.sched_getscheduler(0) if hasattr(os, "sched_getscheduler") else None
        return got, nice_before, os.getpriority(os.PRIO_PROCESS, 0), policy_before, policy_after

    (policy, note), nice_before, nice_after, policy_before, policy_after = in_thread(body)
    assert policy.startswith(("SCHED_FIFO", "nice", "normal"))
    assert (policy.startswith("SCHED_FIFO")) == (note == "")  # a refusal is explained
    assert policy_after == policy_before
    if not policy.startswith("nice"):
        assert nice_after == nice_before


def test_restore_of_nothing_is_harmless():
    restore(None)
    restore(LoopPriority())


def test_quiet_gc_restores_the_collector():
    assert gc.isenabled()
    with quiet_gc():
        assert not gc.isenabled()
        quiet_gc.young()
    assert gc.isenabled()
