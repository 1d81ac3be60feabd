"""An emulated arm: the arm side of the hardware protocol, played by the arm's physics.

:class:`ArmEmulator` answers a controller exactly as a real arm would (``docs/hardware_protocol.md``):
it receives :class:`~drake_cable.hardware.messages.CableCommand` messages and sends
:class:`~drake_cable.hardware.messages.ArmStatus` messages over any
:class:`~drake_cable.hardware.transport.Transport` (``role="arm"``): a pseudo-terminal (the serial
link; :mod:`drake_cable.emulator.process` runs the emulator in its own process, as a real arm has
its own computer), an in-process ``memq://`` LCM link, a network LCM URL.

The arm (:class:`~drake_cable.emulator.physics.ArmPhysics`): the robot's dynamics driven by
position-controlled winches with elastic cables; the status reports encoder lengths (the winch
lengths quantised to ``length_resolution``), the directly actuated joints' encoders, load-cell
tensions (``load_cells``), ``command_seq`` of the last command applied, and ``FAULT_TENSION_LIMIT``
when a cable is at its limit. A ``hold`` command freezes the winch set-points at the current winch
lengths (feed-forward and efforts stay those of the last command); so does the arm's own watchdog
(no valid command for ``command_timeout``). Fault injection: dropped statuses, added delay,
corrupted frames (serial: a flipped payload byte, caught by the CRC; LCM: a truncated message),
stop answering ``stop_after`` seconds after the first command (the arm dies in operation).

The arm starts at rest at the scenario's q_initial, holding it with the minimum-norm static
tensions (winches at l(q₀), feed-forward = those tensions), so it is in equilibrium before the
first command.

Two clocks:

* **real time** (:meth:`ArmEmulator.serve`): the arm's time follows the wall clock; the loop sleeps
  until the next status is due or a command arrives, applies the newest command at the current
  step and sends the status that is due. The physics runs a few steps **ahead** under the current
  command (until just after the next command is expected) in one burst, and a command that
  arrives redoes the steps after its arrival: the statuses are the same as with step-by-step
  simulation, but a burst of steps costs a fraction of the same steps spread over wake-ups (a
  process woken every millisecond runs with cold caches: each step cost ~4× its isolated time on
  the development machine). If the process does not get the CPU for longer than ``real_time.MAX_LAG`` the
  clock slips instead of catching up in a burst (``EmulatorStats.time_slipped``).
* **lock-step** (:meth:`ArmEmulator.lockstep_advance`): the arm's time moves only when the
  controller's loop asks (through a :mod:`drake_cable.emulator.lockstep` clock): apply the
  commands up to the one just sent, each at its own time stamp, simulate to the asked time,
  sending the statuses due on the way (with the fault injection) and one at the asked time
  (always, without faults, so the controller knows the arm has caught up). The result depends
  only on the commands, never on the machine's speed.

Units SI; times in seconds (message ``utime`` fields in µs).
"""

from __future__ import annotations

import collections
import math
import select
import threading
import time

import numpy as np

from drake_cable.config.hardware import EmulatorConfig
from drake_cable.emulator.arm_statuses import ArmStatuses
from drake_cable.emulator.physics import ArmPhysics
from drake_cable.emulator.real_time import POLL_PERIOD, RealTimeServing
from drake_cable.emulator.stats import EmulatorStats
from drake_cable.emulator.status_frame import status_frame_size
from drake_cable.hardware.messages import CableCommand
from drake_cable.hardware.serial_framing import encode_frame
from drake_cable.hardware.transport import SerialTransport
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.statics import minimum_norm_actuation

__all__ = ["ArmEmulator"]

_COMMAND_WAIT = 10.0  # [s] lock-step: longest wait for a command the controller says it sent


def _transport_fd(transport) -> int | None:
    """A file descriptor that becomes readable when ``transport`` has incoming bytes, if any."""
    inner = getattr(transport, "inner", transport)
    port = getattr(inner, "port", None)
    if port is None:
        return None
    fd = getattr(port, "fd", None)
    if isinstance(fd, int):
        return fd
    try:
        return int(port.fileno())
    except Exception:  # noqa: BLE001 - a port without a descriptor
        return None


class ArmEmulator(ArmStatuses, RealTimeServing):
    """The arm side of the link over ``transport`` (see the module docstring).

    Args:
        robot: a :class:`~drake_cable.model.robot.CableRobot`, a bundled robot name or a model path.
            Pass the emulator its own robot object (robots hold a private context and are not
            shared across threads); a name or path loads a fresh one.
        transport: the arm side of the link (``role="arm"``).
        config: the arm model and fault injection (:class:`EmulatorConfig`).
        q_initial: (n,) start configuration (model order); default the robot's q_initial.
        owns_transport: :meth:`close` also closes the transport.
        command_period: the controller's command period [s] (real time: how far the physics runs
            ahead; default 5 ms).
    """

    def __init__(
        self,
        robot,
        transport,
        config: EmulatorConfig | None = None,
        *,
        q_initial=None,
        owns_transport: bool = False,
        command_period: float = 0.005,
    ):
        if getattr(transport, "role", "arm") != "arm":
            raise ValueError(f"transport: must be the arm side, got role {transport.role!r}")
        self.robot = robot if isinstance(robot, CableRobot) else load_robot(robot)
        robot = self.robot
        self.transport = transport
        self.owns_transport = owns_transport
        self.config = config = config or EmulatorConfig()
        self.q_initial = np.array(robot.q_initial if q_initial is None else q_initial, dtype=float)
        if self.q_initial.shape != (robot.n,) or not np.all(np.isfinite(self.q_initial)):
            raise ValueError(f"q_initial: expected {robot.n} finite values for {robot.name}")
        self._m, self._p = robot.m, robot.p
        self._actuated = np.asarray(robot.actuated_coordinates, dtype=int)
        a0 = minimum_norm_actuation(robot, self.q_initial)
        if a0 is None:
            a_min, a_max = robot.actuation_bounds()
            a0 = np.clip(np.where(np.isfinite(a_min), a_min, 0.0), a_min, a_max)
        self._initial_command = np.concatenate([robot.cable_lengths(self.q_initial), a0])
        self.physics = ArmPhysics(robot, config, self.q_initial, self._initial_command)
        # steps simulated ahead in real time: until just after the next command is due
        self._horizon = max(1, math.ceil(command_period / self.physics.h - 1e-9) + 1)
        self._status_period = 1.0 / config.status_rate_hz
        self._rng = np.random.default_rng(config.seed)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._fd = _transport_fd(transport)
        inner = getattr(transport, "inner", transport)
        self._port = inner.port if isinstance(inner, SerialTransport) else None  # the fast path
        self._frame = np.zeros(status_frame_size(self._m, self._p, config.load_cells), dtype=np.uint8)
        self._incoming = getattr(transport, "incoming", None)  # in-process links: set on commands
        self._lock = threading.Lock()  # guards history and stats read from other threads
        self.history: collections.deque = collections.deque(maxlen=200_000)
        self._reset()
        self._warm_up()
        self._reset()

    @classmethod
    def from_scenario(cls, scenario, transport, *, config: EmulatorConfig | None = None, **kwargs):
        """An emulator of ``scenario``'s robot at its q_initial with ``scenario.hardware.emulator``."""
        kwargs.setdefault("command_period", 1.0 / scenario.controller.rate_hz)
        return cls(
            load_robot(scenario.robot_path()),
            transport,
            config or scenario.hardware.emulator,
            q_initial=scenario.q_initial,
            **kwargs,
        )

    # ------------------------------------------------------------------ state

    def _warm_up(self) -> None:
        """One step, one status and one frame before the clock starts, so that compiled kernels
        are loaded (a cold cache compiles them: seconds) before the arm has to keep time."""
        self.physics.step()
        sample = self.physics.sample()
        self._frame_of(sample, 0)
        encode_frame(self._status_of(sample, 0))

    def _reset(self) -> None:
        self.physics.reset(self.q_initial, self._initial_command)
        self._holding = False
        self._last_command_seq = -1
        self._last_command_time: float | None = None
        self._first_command_time: float | None = None
        self._status_seq = 0
        self._next_status = 0.0  # arm time of the next regular status [s]
        self._delayed: collections.deque = collections.deque()
        self._pending: list[CableCommand] = []  # lock-step: received, not yet due
        self._stopped_answering = False
        self._future: dict | None = None  # real time: step → (state, sample) simulated ahead
        self._k_now = 0
        self.stats = EmulatorStats()
        with self._lock:
            self.history.clear()

    @property
    def time(self) -> float:
        """The arm's time [s]."""
        return self.physics.time

    @property
    def q(self) -> np.ndarray:
        """The arm's true configuration (model order)."""
        return self.physics.q.copy()

    def true_history(self) -> dict:
        """The true state at every status sample: ``t`` (N,), ``q`` (N, n), ``winch`` (N, m)."""
        with self._lock:
            rows = list(self.history)
        n, m = self.robot.n, self._m
        if not rows:
            return {"t": np.zeros(0), "q": np.zeros((0, n)), "winch": np.zeros((0, m))}
        return {
            "t": np.array([r[0] for r in rows]),
            "q": np.array([r[1] for r in rows]),
            "winch": np.array([r[2] for r in rows]),
        }

    # ------------------------------------------------------------------ commands

    def _rewind(self) -> None:
        """Real time, before the command changes: back to the current step's state, forgetting the
        steps simulated ahead under the old command."""
        future = self._future
        if future is None:
            return
        k = self._k_now
        if k in future:
            self.physics.restore(future[k][0])
        for step in [s for s in future if s > k]:
            del future[step]

    def _apply(self, cmd: CableCommand, now: float) -> None:
        self._rewind()
        m = self._m
        command = self.physics.command.copy()
        if cmd.hold:
            if not self._holding:
                command[:m] = self.physics.winch
            self._holding = True
            self.stats.hold_commands += 1
        else:
            self._holding = False
            command = np.concatenate([cmd.lengths, cmd.tensions, cmd.efforts])
        self.physics.set_command(command)
        self._last_command_seq = cmd.seq
        self._last_command_time = now
        if self._first_command_time is None:
            self._first_command_time = now
        stats = self.stats
        stats.commands_applied += 1
        mark = (time.monotonic(), stats.statuses_sent)
        if stats._commanded[0] is None:
            stats._commanded[0] = mark
        stats._commanded[1] = mark

    def _receive(self) -> list:
        try:
            return self.transport.receive()
        except Exception as exc:  # noqa: BLE001 - the controller side went away
            self.stats.link_error = f"receive: {type(exc).__name__}: {exc}"
            return []

    def _valid(self, msg, after_seq: int) -> bool:
        return (
            isinstance(msg, CableCommand)
            and msg.seq > after_seq
            and msg.num_cables == self._m
            and msg.num_joints == self._p
        )

    def _check_own_watchdog(self, now: float) -> None:
        """The arm's own command timeout: hold the winches when no command came for too long."""
        cfg = self.config
        if (
            cfg.command_timeout > 0
            and self._last_command_time is not None
            and not self._holding
            and now - self._last_command_time > cfg.command_timeout
        ):
            self._rewind()
            command = self.physics.command.copy()
            command[: self._m] = self.physics.winch
            self.physics.set_command(command)
            self._holding = True
            self.stats.watchdog_holds += 1

    def _poll_commands(self, now: float) -> None:
        """Real time: apply the newest valid command that arrived (older ones are superseded)."""
        newest = None
        for msg in self._receive():
            if not self._valid(msg, max(self._last_command_seq, -1 if newest is None else newest.seq)):
                self.stats.commands_rejected += 1
                continue
            newest = msg
        if newest is not None:
            self._apply(newest, now)
        else:
            self._check_own_watchdog(now)

    # ------------------------------------------------------------------ scripted use

    def advance_to(self, t: float) -> None:
        """Apply the newest command received and simulate to ``t`` [s] (rounded down to a step),
        without waiting for the wall clock and without sending statuses (tests, scripted use)."""
        self._poll_commands(t)
        self.physics.advance_to(t)

    def send_status(self) -> None:
        """Sample and send one status now (with the fault injection of :attr:`config`)."""
        self._status_tick(self.time)
        self._flush_delayed(self.time)

    # ------------------------------------------------------------------ lock-step clock

    def _collect_commands(self, command_seq: int) -> None:
        """Lock-step: move every command received into the pending list; wait (bounded) until the
        one with ``command_seq`` is there (it may still be in the link's buffers)."""
        deadline = None
        while True:
            for msg in self._receive():
                if self._valid(msg, max([self._last_command_seq] + [c.seq for c in self._pending])):
                    self._pending.append(msg)
                else:
                    self.stats.commands_rejected += 1
            have = max([self._last_command_seq] + [c.seq for c in self._pending])
            if have >= command_seq or self._stop.is_set():
                return
            deadline = deadline or time.monotonic() + _COMMAND_WAIT
            if time.monotonic() >= deadline:
                self.stats.link_error = f"lock-step: command {command_seq} did not arrive"
                return
            self._wait(0.002)

    def _run_until(self, t: float, *, before: bool) -> None:
        """Lock-step: simulate to ``t``, sending the regular statuses due on the way (those at or
        before ``t``; strictly before it when ``before``)."""
        while (self._next_status < t - 1e-12) or (not before and self._next_status <= t + 1e-12):
            due = self._next_status
            self.physics.advance_to(due)
            self._flush_delayed(due)
            self._status_tick(due)
            self._next_status = (round(due / self._status_period) + 1) * self._status_period
        self.physics.advance_to(t)
        self._flush_delayed(t)

    def lockstep_advance(self, t: float, command_seq: int = -1) -> int | None:
        """Lock-step: apply the commands up to ``command_seq`` (each at its ``utime``), simulate to
        ``t`` [s] and send the statuses due; returns the ``seq`` of the status sent at ``t``, or None
        when the arm is stopped or no longer answering (a lost arm)."""
        if self._stop.is_set():
            return None
        self.stats.clock = "lock-step"
        self._collect_commands(command_seq)
        self._pending.sort(key=lambda c: c.seq)
        while self._pending and self._pending[0].utime * 1e-6 <= t + 1e-12:
            cmd = self._pending.pop(0)
            at = max(cmd.utime * 1e-6, self.time)
            self._run_until(at, before=True)
            self._apply(cmd, at)
        self._check_own_watchdog(t)
        self._run_until(t, before=False)
        if not self._answering(t):
            return None
        seq = self._status_seq
        if not self._emit("ok", self._new_status()):  # the status at t: always sent, no faults
            return None
        return seq

    def _wait(self, timeout: float, stop_fds: tuple = ()) -> bool:
        """Sleep ≤ ``timeout`` [s], waking early when a command arrives (file descriptor readable,
        or the in-process link's ``incoming`` event). Returns True if a stop fd became readable."""
        if self._fd is None and not stop_fds:
            if self._incoming is not None:
                self._incoming.wait(timeout)
                self._incoming.clear()
            else:
                self._stop.wait(timeout)
            return False
        fds = ([self._fd] if self._fd is not None else []) + list(stop_fds)
        try:
            readable, _, _ = select.select(
                fds, [], [], timeout if self._incoming is None else min(timeout, POLL_PERIOD)
            )
        except (OSError, ValueError):
            readable = None
        if readable and any(fd in readable for fd in stop_fds):
            return True
        if readable is None or (readable and self._fd in readable and self._port_in_waiting() == 0):
            # A pty master whose other end is closed reads as "readable" forever: do not spin.
            self._stop.wait(timeout)
        return False

    def _port_in_waiting(self) -> int:
        port = getattr(getattr(self.transport, "inner", self.transport), "port", None)
        try:
            return int(port.in_waiting)
        except Exception:  # noqa: BLE001
            return 0

    @property
    def stopped(self) -> bool:
        """Whether :meth:`stop` was called (the arm no longer answers)."""
        return self._stop.is_set()

    def stop(self, timeout: float = 2.0) -> None:
        """Stop emulating (the thread, if any, is joined); the arm stops answering."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    def close(self) -> None:
        self.stop()
        if self.owns_transport and not self.transport.closed:
            self.transport.close()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()
