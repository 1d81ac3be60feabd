"""The emulated arm as another device: an :class:`~drake_cable.emulator.arm.ArmEmulator` in a child
process, on its own pseudo-terminal serial link, as a real arm has its own computer.

:class:`EmulatorProcess` starts the child (``python -m drake_cable.emulator``: a fresh interpreter
with its own lock and CPU time; unlike ``multiprocessing`` it never re-imports the caller's main
script), sends it the scenario, waits until it is ready (robot built, compiled kernels loaded: a
cold cache takes seconds), and hands the controller the pty's device path and, in lock-step, the
arm's clock (:mod:`drake_cable.emulator.lockstep`). The child

* pins itself to another CPU than the controller's loop where there are two or more, and asks for
  a real-time priority (:mod:`drake_cable.realtime`; it says what it got);
* ignores SIGINT (Ctrl-C in a terminal reaches the whole process group: the controller sends its
  final hold command first, then stops the arm) and stops on SIGTERM;
* ends on every exit path of the parent: the parent's :meth:`EmulatorProcess.stop` (normal end,
  failure, Ctrl-C, SIGTERM through the CLI's handler), and, if the parent dies without stopping
  it (SIGKILL), at once through its lifeline: its standard input is a pipe only the parent holds
  open, which reads as end-of-file when the parent is gone — it never outlives the parent;
* reports its counters (:class:`~drake_cable.emulator.arm.EmulatorStats`, incl. the achieved status
  rate and its wake-up lateness) to the parent when it stops.

Parent and child talk over a socket pair (``multiprocessing.connection`` messages): the parent
sends ``("start", scenario YAML, lockstep, cpu)``; the child answers ``("ready", device, pid, policy,
note)`` or ``("error", text)``, later ``("stats", dict)``; ``("stop",)`` or a closed socket stops it.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from multiprocessing.connection import Connection
from pathlib import Path

from drake_cable.emulator.arm import ArmEmulator
from drake_cable.emulator.lockstep import ConnectionArmClock, serve_clock
from drake_cable.errors import DrakeCableError
from drake_cable.hardware.transport import FdPort, SerialTransport, open_pty_pair
from drake_cable.realtime import available_cpus, elevate, pin_to_cpu
from drake_cable.scenario import scenario_from_yaml, scenario_to_yaml

__all__ = ["EmulatorProcess", "EmulatorStartError", "child_main"]

#: The folder holding this ``drake_cable`` package.
_PACKAGE_ROOT = str(Path(__file__).resolve().parents[2])
#: [s] how long the parent waits for the child to be ready (a cold numba cache compiles kernels).
START_TIMEOUT = 300.0
#: [s] how long the parent waits for the child's counters when it stops.
STOP_TIMEOUT = 10.0


class EmulatorStartError(DrakeCableError):
    """The emulated arm's process could not start (it died or did not become ready)."""


def child_main(control_fd: int, clock_fd: int | None) -> int:
    """The child process (``python -m drake_cable.emulator CONTROL_FD [CLOCK_FD]``): build the arm on
    a fresh pty, report ready, serve until stopped or orphaned, report its counters."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    control = Connection(control_fd)
    clock = Connection(clock_fd) if clock_fd is not None else None
    try:
        kind, scenario_yaml, lockstep, cpu = control.recv()
        scenario = scenario_from_yaml(scenario_yaml)
    except (EOFError, OSError, ValueError, RuntimeError):
        return 1
    priority = pin_to_cpu(cpu) if cpu is not None else None
    priority = elevate(priority)
    master, device = open_pty_pair()
    transport = SerialTransport(FdPort(master, write_timeout=0.002), "arm")
    try:
        emulator = ArmEmulator.from_scenario(scenario, transport, owns_transport=True)
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises it
        control.send(("error", f"{type(exc).__name__}: {exc}"))
        return 1
    signal.signal(signal.SIGTERM, lambda *_: emulator.stop(timeout=0))
    control.send(("ready", device, os.getpid(), priority.policy, priority.note))
    stop_fds = (control.fileno(), sys.stdin.fileno())  # a stop request, or the parent gone
    try:
        if lockstep:
            serve_clock(emulator, clock, stop_fds=stop_fds)
        else:
            emulator.serve(stop_fds=stop_fds)
    finally:
        stats = emulator.stats
        stats.priority = priority.policy + (f" ({priority.note})" if priority.note else "")
        stats.finish()
        emulator.close()
        try:
            control.send(("stats", stats.as_dict()))
        except (OSError, BrokenPipeError):  # the parent is gone
            pass
    return 0


class EmulatorProcess:
    """An emulated arm in a child process (see the module docstring).

    Args:
        scenario: the hardware scenario (its robot, q_initial and ``hardware.emulator``).
        lockstep: the arm's clock is driven by the controller (:attr:`clock`) instead of the wall
            clock.
        cpu: CPU to pin the child to; default: the lowest CPU when the machine has two or more (the
            controller's loop pins itself to the highest, see :mod:`drake_cable.realtime`), else none.

    Attributes (after :meth:`start`): ``device`` (the pty slave path for the controller), ``pid``,
    ``priority`` (what the child's scheduling request got), ``clock`` (lock-step only), ``stats``
    (a dict, after :meth:`stop`).
    """

    def __init__(self, scenario, *, lockstep: bool = False, cpu: int | None = None):
        self.scenario = scenario
        self.lockstep = lockstep
        cpus = available_cpus()
        self.cpu = cpu if cpu is not None else (cpus[0] if len(cpus) > 1 else None)
        self.process = None
        self.device = ""
        self.pid: int | None = None
        self.priority = ""
        self.clock: ConnectionArmClock | None = None
        self.stats: dict = {}
        self._control = None

    def start(self, timeout: float = START_TIMEOUT) -> EmulatorProcess:
        """Start the child and wait until it serves; raises :class:`EmulatorStartError`."""
        parent_control, child_control = socket.socketpair()
        clock, child_clock = socket.socketpair() if self.lockstep else (None, None)
        fds = [child_control.fileno()] + ([child_clock.fileno()] if child_clock is not None else [])
        try:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "drake_cable.emulator", *map(str, fds)],
                stdin=subprocess.PIPE,  # the lifeline: never written, closed when this process ends
                pass_fds=fds,
                close_fds=True,
                cwd=_PACKAGE_ROOT,  # `-m` looks in the working folder first: find this very package
            )
        finally:
            for sock in (child_control, child_clock):
                if sock is not None:
                    sock.close()
        self._control = Connection(parent_control.detach())
        if clock is not None:
            self.clock = ConnectionArmClock(Connection(clock.detach()))
        try:
            self._control.send(
                ("start", scenario_to_yaml(self._portable_scenario()), self.lockstep, self.cpu)
            )
            if not self._control.poll(timeout):
                raise EmulatorStartError(f"the emulated arm did not start within {timeout:g} s")
            message = self._control.recv()
        except (EOFError, OSError):
            self.kill()
            raise EmulatorStartError(
                f"the emulated arm's process ended while starting (exit code {self.process.returncode})"
            ) from None
        except BaseException:
            self.kill()
            raise
        if message[0] != "ready":
            self.kill()
            raise EmulatorStartError(f"the emulated arm could not start: {message[1]}")
        _, self.device, self.pid, policy, note = message
        self.priority = policy + (f" ({note})" if note else "")
        return self

    def _portable_scenario(self):
        """The scenario with its robot file and source as absolute paths (the child runs in
        another working folder)."""
        s = self.scenario.replace()
        robot = Path(s.robot_path())
        if robot.suffix in (".yaml", ".yml") and robot.exists():
            s.robot = str(robot.resolve())
        if s.source:
            s.source = str(Path(s.source).resolve())
        return s

    @property
    def alive(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def stop(self, timeout: float = STOP_TIMEOUT) -> dict:
        """Ask the child to stop; returns its counters (empty if it died). Always ends the child."""
        if self.process is None:
            return self.stats
        try:
            self._control.send(("stop",))
        except (OSError, BrokenPipeError):  # it stopped already (e.g. its clock closed)
            pass
        try:
            while self._control.poll(timeout):
                message = self._control.recv()
                if message[0] == "stats":
                    self.stats = message[1]
                    break
        except (EOFError, OSError):
            pass
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            pass
        self.kill()
        return self.stats

    def kill(self) -> None:
        """End the child now (SIGTERM, then SIGKILL) and release the pipes."""
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(2.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(2.0)
        if self.process is not None and self.process.stdin is not None:
            self.process.stdin.close()
        for conn in (self._control, getattr(self.clock, "connection", None)):
            if conn is not None:
                try:
                    conn.close()
                except OSError:
                    pass

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
        return False
