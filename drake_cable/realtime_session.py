"""What a run does around its loop when the station is hardware: connect to the arm, keep real
time (priority, pinning, a quiet garbage collector, a short thread switch interval), check the
link every tick (watchdog, arm faults, signals, the loop's lag behind the wall clock), send the
final hold command, and report the loop's timing.

:class:`HardwareSession` is used by :func:`drake_cable.run_loop.simulate`; nothing here runs for a
simulated station. In lock-step (an emulated arm driven by the loop's clock) there is no pacing,
no priority and no lag check. Details of the loop's timing: docs/hardware_mode.md.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time

import numpy as np

from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.hardware.messages import FAULT_EMERGENCY_STOP, FAULT_MOTOR
from drake_cable.realtime import LoopPriority, available_cpus, elevate, pin_to_cpu, quiet_gc, restore
from drake_cable.systems.hardware_interface import HardwareStatus

__all__ = ["HARDWARE_SWITCH_INTERVAL", "HardwareSession", "loop_timing"]

#: Python's thread switch interval during a hardware run [s]: the link reader gets the interpreter
#: within this time (the default 5 ms is a whole control period).
HARDWARE_SWITCH_INTERVAL = 5e-4


def _percentiles(values, *qs) -> list:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return [None if values.size == 0 else float(np.percentile(values, q)) for q in qs]


def loop_timing(built, trace: dict, cpu_share: float | None = None) -> dict:
    """``loop_timing_ms`` of a hardware run [ms]: the controller's tick time (``tick_*``), the
    command computation (forward dynamics, limits, message; ``command_*``), their sum per tick
    (``step_*``), the deviation of the interval between consecutive sends from the period
    (``period_jitter_*``), the latency send → first status acknowledging that command
    (``latency_*``), and the deadline misses: ticks whose command left after the tick's period
    had ended (``deadline_misses``; ``deadline_overrun_*`` how late the latest ones were).

    In lock-step (``clock`` = ``"lock-step"``) the send times and latencies are in the arm's
    simulated time (jitter 0, latency the arm's answer delay) and there are no deadlines; tick and
    command times are always wall-clock. ``cpu_share``: the process's CPU time over the run's wall
    time (all threads; 1.0 = one CPU busy).
    """
    hw = built.hardware
    timing = hw.timing
    diag = trace["diagnostics"]
    tick = ControllerDiagnostics(diag.T).tick_time * 1e3 if len(trace["t"]) else np.zeros(0)
    command = np.asarray(timing.command_compute) * 1e3
    k = min(len(tick), len(command))
    step = tick[:k] + command[:k]
    jitter = timing.period_jitter(built.period) * 1e3
    latency = np.asarray(timing.latencies) * 1e3
    overrun = np.zeros(0) if hw.lockstep else timing.deadline_overruns(built.period) * 1e3
    out = {"clock": "lock-step" if hw.lockstep else "real time"}
    for name, values in (
        ("tick", tick),
        ("command", command),
        ("step", step),
        ("period_jitter", jitter),
        ("latency", latency),
    ):
        p50, p99, p100 = _percentiles(values, 50, 99, 100)
        out.update({f"{name}_p50": p50, f"{name}_p99": p99, f"{name}_max": p100})
    out["step_mean"] = _percentiles(step, 50)[0] if step.size == 0 else float(np.mean(step))
    out["commands_sent"] = len(timing.send_times)
    out["commands_acknowledged"] = len(timing.latencies)
    out["deadline_misses"] = int(np.count_nonzero(overrun > 0.0))
    late = overrun[overrun > 0.0]
    out["deadline_overrun_p99"], out["deadline_overrun_max"] = _percentiles(late, 99, 100)
    out["cpu_share"] = cpu_share
    return out


class _StopSignals:
    """While a hardware loop runs in the main thread, SIGINT (unless ignored) and SIGTERM set a flag
    that the loop checks after every tick, instead of raising inside a callback (an exception
    raised in a compiled kernel turns into a SystemError): the run then ends cleanly as the
    failure "interrupted", with the hold command sent and the outputs complete."""

    def __init__(self):
        self.received: str | None = None
        self._previous: dict = {}

    def _handler(self, signum, frame) -> None:
        self.received = signal.Signals(signum).name

    def install(self) -> None:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                if signal.getsignal(sig) is not signal.SIG_IGN:
                    self._previous[sig] = signal.signal(sig, self._handler)

    def uninstall(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}

    def reason(self) -> str | None:
        if self.received is None:
            return None
        return "interrupted" if self.received == "SIGINT" else f"interrupted ({self.received})"


class HardwareSession:
    """The hardware part of one run (see the module docstring): ``start`` before the loop (returns
    a failure reason when the arm did not answer), ``check`` after every tick, ``finish``
    always, ``summary_extras`` / ``trace_extras`` for the outputs."""

    def __init__(self, built, on_start=None):
        self.built = built
        self.hw = built.hardware
        self.on_start = on_start
        context = built.simulator.get_mutable_context()
        self.context = context
        self.hw_context = self.hw.GetMyMutableContextFromRoot(context)
        self.priority: LoopPriority | None = None
        self.stop = _StopSignals()
        self._switch_interval = sys.getswitchinterval()
        self._gc = None
        self.wall0 = time.perf_counter()
        self.cpu0 = time.process_time()

    # ------------------------------------------------------------------ before and after the loop

    def start(self) -> str | None:
        """Keep real time (unless lock-step), connect, re-anchor the pacing; the failure reason
        when the arm did not answer or a signal came while connecting."""
        hw = self.hw
        cfg = hw.config
        self.stop.install()
        if not hw.lockstep:
            sys.setswitchinterval(HARDWARE_SWITCH_INTERVAL)
            self._gc = quiet_gc().__enter__()  # a full collection can take longer than the watchdog allows
            priority = pin_to_cpu(available_cpus()[-1]) if cfg.pin_threads else LoopPriority()
            self.priority = (
                elevate(priority) if cfg.realtime_priority else priority
            )  # the reader thread inherits it
        connected = hw.connect(self.hw_context)
        built = self.built
        for logger in built.loggers.values():
            logger.FindMutableLog(self.context).Clear()
        built.simulator.Initialize()  # logs t_0 with the first status; real-time pacing starts now
        self.wall0 = time.perf_counter()
        self.cpu0 = time.process_time()
        hw.timing.anchor = self.wall0
        if not connected:
            where = cfg.lcm.lcm_url if cfg.transport == "lcm" else cfg.serial_port
            hint = (
                " (memq:// reaches only an arm in the same process: drake-cable run --emulate)"
                if cfg.transport == "lcm" and where.startswith("memq")
                else ""
            )
            return (
                f"watchdog: no status from the arm within connect_timeout {cfg.connect_timeout:g} s "
                f"over {cfg.transport} {where}{hint}" + (f" ({hw.link_error})" if hw.link_error else "")
            )
        if self.stop.reason() is not None:
            return self.stop.reason()
        if self.on_start is not None:
            self.on_start()
        return None

    def finish(self) -> None:
        """Whatever ended the run: the hold command, the reader stopped, settings restored."""
        try:
            try:
                self.hw.send_hold(self.hw_context)
            finally:
                self.hw.disconnect()
        finally:
            self.stop.uninstall()
            sys.setswitchinterval(self._switch_interval)
            if self._gc is not None:
                self._gc.__exit__(None, None, None)
            restore(self.priority)

    def interrupted(self, exc: KeyboardInterrupt) -> tuple[str, float]:
        """A KeyboardInterrupt that escaped a callback (outside the main thread's handler):
        the failure reason and the last whole tick."""
        period = self.built.period
        reason = "interrupted" + (f" ({exc.args[0]})" if exc.args else "")
        return reason, max(0.0, math.floor(self.context.get_time() / period - 1e-9) * period)

    # ------------------------------------------------------------------ every tick

    def state(self) -> np.ndarray:
        """The state the checks look at: the estimate (there is no plant)."""
        est_context = self.built.estimator.GetMyContextFromRoot(self.context)
        return self.built.estimator.GetOutputPort("state_estimate").Eval(est_context)[: self.built.robot.n]

    def check(self, t: float) -> str | None:
        """After the tick ending at diagram time ``t``: the link, the arm, a signal, the lag."""
        status = self.hw.status(self.hw_context)
        cfg = self.hw.config
        if status.watchdog >= 0.5:
            reason = (
                f"watchdog: no valid arm status for {cfg.watchdog_periods} control periods "
                f"({cfg.watchdog_periods * self.built.period * 1e3:.0f} ms); hold commands sent"
            )
            return reason + (f" ({self.hw.link_error})" if self.hw.link_error else "")
        fault = int(status.arm_fault)
        if fault & FAULT_EMERGENCY_STOP:
            return "arm fault: emergency stop"
        if fault & FAULT_MOTOR:
            return "arm fault: motor fault"
        if self.stop.reason() is not None:
            return self.stop.reason()
        if self.hw.lockstep:
            return None
        lag = time.perf_counter() - self.wall0 - t / cfg.realtime_rate
        if lag > cfg.max_loop_lag:
            return (
                f"deadline: the loop fell {lag * 1e3:.0f} ms behind real time (max_loop_lag "
                f"{cfg.max_loop_lag * 1e3:.0f} ms; a busy machine without real-time priority?); hold commands sent"
            )
        return None

    # ------------------------------------------------------------------ outputs

    def trace_extras(self) -> dict:
        """The raw timing records [s] (their own lengths, not one row per tick)."""
        timing = self.hw.timing
        sends = np.asarray(timing.send_times, dtype=float)
        overruns = timing.deadline_overruns(self.built.period) if not self.hw.lockstep else np.zeros(0)
        return {
            "loop_send_times": sends - sends[0] if sends.size else sends,
            "loop_command_compute": np.asarray(timing.command_compute, dtype=float),
            "loop_latencies": np.asarray(timing.latencies, dtype=float),
            "loop_deadline_overruns": np.asarray(overruns, dtype=float),
        }

    def summary_extras(self, trace: dict, wall: float) -> dict:
        """The summary's hardware keys (loop timing, priority, the link's counters)."""
        hw = self.hw
        status = hw.status(self.hw_context)
        cpu_share = (time.process_time() - self.cpu0) / wall if wall > 0 else None
        faults = HardwareStatus(trace["hardware_status"].T).arm_fault.astype(int) if len(trace["t"]) else []
        priority = self.priority
        return {
            "loop_timing_ms": loop_timing(self.built, trace, cpu_share),
            "loop_priority": "lock-step"
            if priority is None
            else priority.policy + (f" ({priority.note})" if priority.note else ""),
            "frames_rejected": int(status.frames_rejected),
            "frames_rejected_by_reason": hw.transport.rejected,
            "statuses_rejected": int(status.statuses_rejected),
            "commands_limited": int(status.commands_limited),
            "hold_commands": int(status.hold_commands),
            "watchdog_tripped": bool(status.watchdog >= 0.5),
            "arm_fault_bits": int(np.bitwise_or.reduce(faults)) if len(faults) else 0,
            "link_error": hw.link_error,
            "transport": hw.config.transport,
        }
