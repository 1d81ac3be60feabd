"""Run a scenario: build its closed loop (around the simulated plant, or the arm), simulate,
write the outputs (the folder is checked first) — :func:`run_scenario`; and one hardware run against an emulated arm,
:func:`run_with_emulator`."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

from drake_cable.closed_loop import build_closed_loop
from drake_cable.config.scenario import Scenario
from drake_cable.emulator.in_process import emulated_arm
from drake_cable.emulator.process import EmulatorProcess
from drake_cable.emulator.stats import EmulatorStats
from drake_cable.errors import HardwareError
from drake_cable.hardware.transport import open_serial_transport
from drake_cable.outputs import prepare_run_folder, write_run
from drake_cable.run_loop import RunResult, simulate
from drake_cable.scenario import load_scenario

__all__ = ["run_scenario", "run_with_emulator"]


def run_scenario(
    scenario: Scenario | str | Path,
    out_dir: str | Path | None = None,
    *,
    progress: bool = False,
    transport=None,
    lcm=None,
    clock=None,
    animation: bool = True,
) -> RunResult:
    """Build, simulate and (with ``out_dir``) write one scenario run (a Scenario, a file or a
    shipped scenario's name; ``animation``: also animation.html). Hardware mode: ``transport`` / ``lcm`` / ``clock`` as for
    :func:`~drake_cable.closed_loop.build_closed_loop`; a link the station opened itself is
    closed at the end."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if out_dir is not None:
        prepare_run_folder(out_dir)  # before the run: a bad folder must not cost the run
    built = build_closed_loop(scenario, transport=transport, lcm=lcm, clock=clock)
    try:
        result = simulate(built, progress=progress)
    finally:
        built.close()
    if out_dir is not None:
        write_run(result, out_dir, scenario, built.robot, animation=animation)
    return result


def _stats_summary(stats: dict, where: str) -> dict:
    return {"where": where} | {
        k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in stats.items()
    }


def run_with_emulator(
    scenario,
    out_dir=None,
    *,
    via: str = "serial",
    process: bool = True,
    lockstep: bool = False,
    config=None,
    progress: bool = False,
    announce=None,
    animation: bool = True,
) -> tuple:
    """Run the hardware scenario against an emulated arm; returns ``(RunResult, EmulatorStats)``.

    ``process`` (default): the arm in a child process over a pseudo-terminal
    (:class:`~drake_cable.emulator.process.EmulatorProcess`; ``via`` must be ``"serial"``); else in
    this process over ``via`` (``"lcm"``: ``memq://``, or ``"serial"``). ``lockstep``: the arm's
    clock follows the loop (the same result on any machine) instead of the wall clock. The
    summary gets an ``emulator`` section (its counters). With ``out_dir`` the run's outputs are
    written as by ``run_scenario``. ``announce``: called with one line naming the arm's process
    once it serves (e.g. ``print``).
    """
    if out_dir is not None:
        prepare_run_folder(out_dir)
    if scenario.mode != "hardware":
        scenario = scenario.replace(mode="hardware")
    if config is not None:
        scenario = scenario.replace()
        scenario.hardware.emulator = config
    if process:
        if via != "serial":
            raise ValueError("an emulated arm in another process talks over serial (a pty): via='serial'")
        with EmulatorProcess(scenario, lockstep=lockstep) as arm:
            try:
                transport = open_serial_transport(
                    arm.device, "controller", baudrate=scenario.hardware.baudrate
                )
            except (OSError, ValueError) as exc:  # pyserial's SerialException is an OSError
                state = "running" if arm.alive else f"ended with exit code {arm.process.returncode}"
                raise HardwareError(
                    f"cannot open the emulated arm's pty {arm.device} (its process {state}): {exc}"
                ) from None
            if announce is not None:
                announce(f"emulated arm: child process {arm.pid} on {arm.device} ({arm.priority})")
            try:
                built = build_closed_loop(scenario, transport=transport, clock=arm.clock)
                started = (lambda: announce("connected: the loop runs")) if announce is not None else None
                try:
                    result = simulate(built, progress=progress, on_start=started)
                finally:
                    built.close()
            finally:
                transport.close()
            stats = arm.stop()
        where = f"child process {arm.pid} ({arm.priority})"
    else:
        with emulated_arm(scenario, via, start=False, lockstep=lockstep) as arm:
            built = build_closed_loop(scenario, transport=arm.transport, clock=arm.clock)
            if not lockstep:
                arm.emulator.start()  # after the build: the link carries no backlog
            try:
                result = simulate(built, progress=progress)
            finally:
                built.close()
                arm.stop()
            arm.emulator.stats.finish()
            stats = arm.emulator.stats.as_dict()
        where = "this process"
    result.summary["emulator"] = _stats_summary(stats, where)
    if out_dir is not None:
        write_run(result, out_dir, scenario, built.robot, animation=animation)
    known = {f.name for f in fields(EmulatorStats)}
    return result, EmulatorStats(**{k: v for k, v in stats.items() if k in known})
