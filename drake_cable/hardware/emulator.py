"""An emulated arm: the arm side of the hardware protocol, played by a Drake simulation in real time.

:class:`ArmEmulator` answers a controller exactly as a real arm would (``docs/hardware_protocol.md``):
it receives :class:`~drake_cable.hardware.messages.CableCommand` messages and sends
:class:`~drake_cable.hardware.messages.ArmStatus` messages at its own rate over any
:class:`~drake_cable.hardware.transport.Transport` (``role="arm"``): an in-process ``memq://`` LCM link,
a pseudo-terminal, a network LCM URL.

The arm model (see ``docs/hardware_mode.md``):

* the robot's plant from :func:`~drake_cable.systems.robot_plant.add_cable_robot` (continuous,
  discrete with step ``time_step``), optional viscous joint friction (joint damping);
* position-controlled winches (:class:`WinchDrive`): each winch length l_w follows the commanded
  length with a first-order lag τ_w, l̇_w = (l_cmd − l_w)/τ_w;
* elastic cables: f = clip(f_ff + k (l(q) − l_w) + c (l̇(q) − l̇_w), 0, f_limit) (:func:`winch_tensions`),
  f_ff the command's feed-forward tension; the command's joint efforts act directly on the directly
  actuated joints (hybrid robots);
* status: encoder lengths = the winch lengths quantised to ``length_resolution``, joint encoders of the
  directly actuated joints quantised to ``joint_resolution``, load-cell tensions (if ``load_cells``),
  ``command_seq`` of the last command applied, ``FAULT_TENSION_LIMIT`` when a cable is at its limit;
* a ``hold`` command freezes the winch set-points at the current winch lengths (feed-forward and
  efforts stay those of the last command); so does the arm's own watchdog (no valid command for
  ``command_timeout``);
* fault injection: dropped statuses, added delay, corrupted frames (serial: a flipped payload byte,
  caught by the CRC; LCM: a truncated message), stop answering after some time.

The emulated robot starts at rest at the scenario's q_initial, holding it with the minimum-norm static
tensions (winches at l(q₀), feed-forward = those tensions), so it is in equilibrium before the first
command. Its simulation advances with the wall clock. Use :meth:`ArmEmulator.start` for a thread
(in-process) or :meth:`ArmEmulator.serve` to run in the calling thread (``drake-cable emulate``);
:meth:`ArmEmulator.stop` ends either.
"""

from __future__ import annotations

import collections
import gc
import math
import os
import select
import threading
import time
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from drake_cable.hardware.config import EmulatorConfig
from drake_cable.hardware.messages import FAULT_TENSION_LIMIT, ArmStatus, CableCommand, status_to_lcm
from drake_cable.hardware.serial_framing import encode_frame

__all__ = ["ArmEmulator", "EmulatorStats", "WinchDrive", "winch_tensions"]

_POLL_PERIOD = 0.001  # [s] command polling of links without a file descriptor or event
_MAX_LAG = 0.01  # [s] largest lag of the simulation behind the wall clock before the clock slips


def _lower_priority(increment: int = 10) -> int | None:
    """Lower the calling thread's scheduling priority (Linux: per-thread nice); returns the old one."""
    if not hasattr(os, "setpriority") or not hasattr(threading, "get_native_id"):
        return None
    try:
        tid = threading.get_native_id()
        old = os.getpriority(os.PRIO_PROCESS, tid)
        os.setpriority(os.PRIO_PROCESS, tid, min(19, old + increment))
        return old
    except OSError:
        return None


def _restore_priority(old: int | None) -> None:
    if old is None:
        return
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), old)
    except OSError:  # raising a priority back may need privileges
        pass


def winch_tensions(
    lengths, length_rates, winch_lengths, winch_rates, feed_forward, stiffness, damping, limit
) -> np.ndarray:
    """Cable tensions of position-controlled winches with elastic cables [N]:

    f = clip(f_ff + k (l − l_w) + c (l̇ − l̇_w), 0, limit)

    with l, l̇ the cable lengths [m] and rates [m/s] of the arm's configuration, l_w, l̇_w the winch
    lengths and rates, k [N/m], c [N·s/m]. Cables only pull (f ≥ 0); a NaN tension becomes 0.
    """
    f = (
        np.asarray(feed_forward, dtype=float)
        + stiffness * (np.asarray(lengths) - np.asarray(winch_lengths))
        + damping * (np.asarray(length_rates) - np.asarray(winch_rates))
    )
    f = np.clip(f, 0.0, limit)
    f[np.isnan(f)] = 0.0
    return f


@dataclass
class _WinchTerms:
    actuation: np.ndarray  # (m+p,) [f; τ]
    stretch: np.ndarray  # (m,) l(q) − l_w [m]


class WinchDrive(LeafSystem):
    """Position-controlled winches and elastic cables of the emulated arm (discrete, step h).

    Inputs:
        ``plant_state``: the plant's [q; v], Drake order.
        ``command``: [l_cmd (m) [m]; f_ff (m) [N]; τ (p) [N or N·m]], model order.
    State (discrete, updated every h = ``config.time_step`` with the plant):
        l_w (m) [m], the winch (encoder) lengths, a first-order lag of l_cmd:
        l_w ← l_cmd + (l_w − l_cmd)·exp(−h/τ_w) (exact for a command held over the step).
    Outputs:
        ``actuation``: a = [f; τ] for :class:`~drake_cable.systems.cable_actuation.CableActuation`,
        f from :func:`winch_tensions` with l̇_w = (l_cmd − l_w)/τ_w. It is computed once per state
        (a cache entry, also read by :meth:`terms`), so reading it between steps costs nothing extra.
    """

    def __init__(self, robot, config: EmulatorConfig):
        super().__init__()
        from pydrake.common.value import AbstractValue
        from pydrake.systems.framework import ValueProducer

        self.robot = robot
        self.config = config
        m, p = robot.m, robot.p
        self._m = m
        self._nq = robot.plant.num_positions()
        nv = robot.plant.num_velocities()
        self._decay = math.exp(-config.time_step / config.winch_time_constant)
        self._plant_state = self.DeclareVectorInputPort("plant_state", self._nq + nv)
        self._command = self.DeclareVectorInputPort("command", 2 * m + p)
        self._winch = self.DeclareDiscreteState(m)
        self._cache = self.DeclareCacheEntry(
            "winch terms",
            ValueProducer(
                allocate=lambda: AbstractValue.Make(_WinchTerms(np.zeros(m + p), np.zeros(m))),
                calc=self._calc_terms,
            ),
            {self.all_input_ports_ticket(), self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "actuation",
            BasicVector(m + p),
            lambda context, output: output.SetFromVector(self._cache.Eval(context).actuation),
            prerequisites_of_calc={self._cache.ticket()},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(config.time_step, 0.0, self._update)

    def winch_lengths(self, context) -> np.ndarray:
        return context.get_discrete_state(self._winch).get_value().copy()

    def set_winch_lengths(self, context, lengths) -> None:
        context.get_mutable_discrete_state(self._winch).SetFromVector(np.asarray(lengths, dtype=float))

    def terms(self, context) -> tuple[np.ndarray, np.ndarray]:
        """(f, l(q) − l_w) at ``context``'s state: the tensions [N] the next step applies and the
        cable stretches [m]."""
        terms = self._cache.Eval(context)
        return terms.actuation[: self._m].copy(), terms.stretch.copy()

    def _calc_terms(self, context, value) -> None:
        cfg = self.config
        m = self._m
        x = self._plant_state.Eval(context)
        command = self._command.Eval(context)
        winch = context.get_discrete_state(self._winch).get_value()
        cables = self.robot.cable_state(self.robot.info.from_drake_q(x[: self._nq]), jacobian=True)
        rates = cables.L @ x[self._nq :]
        f = winch_tensions(
            cables.lengths,
            rates,
            winch,
            (command[:m] - winch) / cfg.winch_time_constant,
            command[m : 2 * m],
            cfg.cable_stiffness,
            cfg.cable_damping,
            cfg.tension_limit,
        )
        value.set_value(_WinchTerms(np.concatenate([f, command[2 * m :]]), cables.lengths - winch))

    def _update(self, context, discrete_state) -> None:
        target = self._command.Eval(context)[: self._m]
        winch = context.get_discrete_state(self._winch).get_value()
        discrete_state.get_mutable_vector(self._winch).SetFromVector(target + (winch - target) * self._decay)


@dataclass
class EmulatorStats:
    """Counters of an emulator (see :meth:`ArmEmulator.stats`)."""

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
    served: float = 0.0  # wall-clock time spent in serve() [s]
    cpu_time: float = 0.0  # CPU time of the serving thread [s]
    link_error: str = ""


class ArmEmulator:
    """The arm side of the link over ``transport`` (see the module docstring).

    Args:
        robot: a :class:`~drake_cable.model.robot.CableRobot`, a bundled robot name or a model path.
            Pass the emulator its own robot object (robots hold a private context and are not
            shared across threads); a name or path loads a fresh one.
        transport: the arm side of the link (``role="arm"``).
        config: the arm model and fault injection (:class:`EmulatorConfig`).
        q_initial: (n,) start configuration (model order); default the robot's q_initial.
        owns_transport: :meth:`close` also closes the transport.
        background: for an emulator in the controller's process: :meth:`serve` runs on the CPU of the
            process's hardware loop (:class:`~drake_cable.systems.hardware.LoopCpu`) at a lower
            scheduling priority (nice +10), so the controller keeps its timing and the emulator
            absorbs the delays (a real arm has its own computer). Linux only.
    """

    def __init__(
        self,
        robot,
        transport,
        config: EmulatorConfig | None = None,
        *,
        q_initial=None,
        owns_transport: bool = False,
        background: bool = False,
    ):
        from drake_cable.model.robot import CableRobot, load_robot
        from drake_cable.model.statics import minimum_norm_actuation
        from drake_cable.systems.robot_plant import add_cable_robot

        if getattr(transport, "role", "arm") != "arm":
            raise ValueError(f"transport: must be the arm side, got role {transport.role!r}")
        self.robot = robot if isinstance(robot, CableRobot) else load_robot(robot)
        robot = self.robot
        self.transport = transport
        self.owns_transport = owns_transport
        self.background = background
        self.config = config = config or EmulatorConfig()
        self.q_initial = np.array(robot.q_initial if q_initial is None else q_initial, dtype=float)
        if self.q_initial.shape != (robot.n,) or not np.all(np.isfinite(self.q_initial)):
            raise ValueError(f"q_initial: expected {robot.n} finite values for {robot.name}")
        m, p = robot.m, robot.p
        self._m, self._p = m, p
        a0 = minimum_norm_actuation(robot, self.q_initial)
        if a0 is None:
            a_min, a_max = robot.actuation_bounds()
            a0 = np.clip(np.where(np.isfinite(a_min), a_min, 0.0), a_min, a_max)
        self._a0 = np.asarray(a0, dtype=float)
        self._l0 = robot.cable_lengths(self.q_initial)
        builder = DiagramBuilder()
        systems = add_cable_robot(builder, robot, time_step=config.time_step, name=f"{robot.name}_emulated")
        self.plant = systems.plant
        self.winches = builder.AddSystem(WinchDrive(robot, config))
        self.winches.set_name("winches")
        builder.Connect(self.plant.get_state_output_port(), self.winches.GetInputPort("plant_state"))
        builder.Connect(self.winches.GetOutputPort("actuation"), systems.actuation.GetInputPort("actuation"))
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self._context = self.simulator.get_mutable_context()
        self._plant_context = self.plant.GetMyMutableContextFromRoot(self._context)
        self._winch_context = self.winches.GetMyMutableContextFromRoot(self._context)
        self._command_port = self.winches.GetInputPort("command")
        self._rng = np.random.default_rng(config.seed)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._fd = self._transport_fd()
        self._incoming = getattr(transport, "incoming", None)  # in-process links: set on commands
        self._lock = threading.Lock()  # guards history and stats read from other threads
        self.history: collections.deque = collections.deque(maxlen=200_000)
        self._reset()

    @classmethod
    def from_scenario(cls, scenario, transport, *, config: EmulatorConfig | None = None, **kwargs):
        """An emulator of ``scenario``'s robot at its q_initial with ``scenario.hardware.emulator``."""
        from drake_cable.model.robot import load_robot

        q0 = scenario.q_initial
        return cls(
            load_robot(scenario.robot_path()),
            transport,
            config or scenario.hardware.emulator,
            q_initial=q0,
            **kwargs,
        )

    # ------------------------------------------------------------------ state

    def _reset(self) -> None:
        robot = self.robot
        self._context.SetTime(0.0)
        self.plant.SetPositions(self._plant_context, robot.info.to_drake_q(self.q_initial))
        self.plant.SetVelocities(self._plant_context, np.zeros(self.plant.num_velocities()))
        self.winches.set_winch_lengths(self._winch_context, self._l0)
        if self.config.joint_friction > 0:
            for index in self.plant.GetJointIndices():
                joint = self.plant.get_joint(index)
                if joint.num_velocities() > 0:
                    joint.SetDampingVector(
                        self._plant_context, np.full(joint.num_velocities(), self.config.joint_friction)
                    )
        m = self._m
        self._command = np.concatenate([self._l0, self._a0[:m], self._a0[m:]])
        self._command_port.FixValue(self._winch_context, self._command)
        self._holding = False
        self._last_command_seq = -1
        self._last_command_time: float | None = None
        self._status_seq = 0
        self._steps = 0
        self._delayed: collections.deque = collections.deque()
        self.stats = EmulatorStats()
        self.simulator.Initialize()

    def _transport_fd(self) -> int | None:
        inner = getattr(self.transport, "inner", self.transport)
        port = getattr(inner, "port", None)
        if port is None:
            return None
        fd = getattr(port, "fd", None)
        if isinstance(fd, int):
            return fd
        try:
            return int(port.fileno())
        except Exception:  # noqa: BLE001
            return None

    @property
    def time(self) -> float:
        """Simulated time of the arm [s] (real time since :meth:`serve` started)."""
        return self._context.get_time()

    @property
    def q(self) -> np.ndarray:
        """The arm's true configuration (model order)."""
        return self.robot.info.from_drake_q(self.plant.GetPositions(self._plant_context)).copy()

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

    def _apply(self, cmd: CableCommand, now: float) -> None:
        m = self._m
        if cmd.hold:
            if not self._holding:
                self._command[:m] = self.winches.winch_lengths(self._winch_context)
            self._holding = True
            self.stats.hold_commands += 1
        else:
            self._holding = False
            self._command = np.concatenate([cmd.lengths, cmd.tensions, cmd.efforts])
        self._command_port.FixValue(self._winch_context, self._command)
        self._last_command_seq = cmd.seq
        self._last_command_time = now
        self.stats.commands_applied += 1

    def _poll_commands(self, now: float) -> None:
        try:
            messages = self.transport.receive()
        except Exception as exc:  # noqa: BLE001 - the controller side went away
            self.stats.link_error = f"receive: {type(exc).__name__}: {exc}"
            messages = []
        newest = None
        for msg in messages:
            if (
                not isinstance(msg, CableCommand)
                or msg.seq <= max(self._last_command_seq, -1 if newest is None else newest.seq)
                or msg.num_cables != self._m
                or msg.num_joints != self._p
            ):
                self.stats.commands_rejected += 1
                continue
            newest = msg
        if newest is not None:
            self._apply(newest, now)
        elif (
            self.config.command_timeout > 0
            and self._last_command_time is not None
            and not self._holding
            and now - self._last_command_time > self.config.command_timeout
        ):
            m = self._m
            self._command[:m] = self.winches.winch_lengths(self._winch_context)
            self._command_port.FixValue(self._winch_context, self._command)
            self._holding = True
            self.stats.watchdog_holds += 1

    # ------------------------------------------------------------------ status

    def _quantise(self, values: np.ndarray, step: float) -> np.ndarray:
        return values if step <= 0 else np.round(values / step) * step

    def make_status(self) -> ArmStatus:
        """The status of the current simulated state (without sending it)."""
        cfg = self.config
        winch = self.winches.winch_lengths(self._winch_context)
        f, stretch = self.winches.terms(self._winch_context)
        q = self.q
        stats = self.stats
        stats.max_stretch = max(stats.max_stretch, float(np.max(np.abs(stretch))))
        stats.max_tension = max(stats.max_tension, float(np.max(f)))
        with self._lock:
            self.history.append((self.time, q, winch))
        status = ArmStatus(
            utime=int(round(self.time * 1e6)),
            seq=self._status_seq,
            command_seq=self._last_command_seq,
            lengths=self._quantise(winch, cfg.length_resolution),
            joint_positions=self._quantise(q[self.robot.actuated_coordinates], cfg.joint_resolution),
            tensions=f if cfg.load_cells else None,
            fault=FAULT_TENSION_LIMIT if np.any(f >= cfg.tension_limit) else 0,
        )
        self._status_seq += 1
        return status

    def _corrupted_send(self, status: ArmStatus) -> None:
        """Send ``status`` damaged: serial frames get one payload byte flipped (the CRC fails), LCM
        messages are truncated (they do not decode)."""
        transport = self.transport
        inner = getattr(transport, "inner", transport)
        lock = getattr(transport, "lock", None)
        if hasattr(inner, "port"):
            frame = bytearray(encode_frame(status))
            i = int(self._rng.integers(6, len(frame) - 2))
            frame[i] ^= 0xFF
            inner.port.write(bytes(frame))
        else:
            data = status_to_lcm(status).encode()
            cut = int(self._rng.integers(9, len(data)))
            if lock is not None:
                with lock:
                    inner.lcm.Publish(inner.send_channel, data[:cut])
            else:
                inner.lcm.Publish(inner.send_channel, data[:cut])

    def _emit(self, kind: str, status: ArmStatus) -> None:
        try:
            if kind == "corrupt":
                self._corrupted_send(status)
                self.stats.statuses_corrupted += 1
            else:
                self.transport.send(status)
                self.stats.statuses_sent += 1
        except (TimeoutError, BlockingIOError):
            self.stats.statuses_unsent += 1
        except Exception as exc:  # noqa: BLE001 - the controller side went away: keep emulating
            self.stats.statuses_unsent += 1
            self.stats.link_error = f"send: {type(exc).__name__}: {exc}"

    def _status_tick(self, now: float) -> None:
        cfg = self.config
        status = self.make_status()
        if cfg.stop_after > 0 and now >= cfg.stop_after:
            self.stats.statuses_dropped += 1
            return
        if cfg.drop_probability > 0 and self._rng.random() < cfg.drop_probability:
            self.stats.statuses_dropped += 1
            return
        kind = (
            "corrupt"
            if cfg.corrupt_probability > 0 and self._rng.random() < cfg.corrupt_probability
            else "ok"
        )
        if cfg.added_delay > 0:
            self._delayed.append((now + cfg.added_delay, kind, status))
        else:
            self._emit(kind, status)

    def _flush_delayed(self, now: float) -> None:
        while self._delayed and self._delayed[0][0] <= now:
            _, kind, status = self._delayed.popleft()
            self._emit(kind, status)

    # ------------------------------------------------------------------ loop

    def advance_to(self, t: float) -> None:
        """Apply the newest command received and simulate to ``t`` [s] (rounded down to a step),
        without waiting for the wall clock (tests, scripted use)."""
        self._poll_commands(t)
        target = math.floor(t / self.config.time_step + 1e-9)
        if target > self._steps:
            self._steps = target
            self.simulator.AdvanceTo(target * self.config.time_step)

    def send_status(self) -> None:
        """Sample and send one status now (with the fault injection of :attr:`config`)."""
        self._status_tick(self.time)
        self._flush_delayed(self.time)

    def serve(self, duration: float | None = None) -> EmulatorStats:
        """Emulate in the calling thread, in real time, until :meth:`stop` (or ``duration`` [s]).

        The loop wakes at each status time and when a command arrives; it then simulates up to the
        current time (whole steps), applies the newest command and sends the status that is due.
        The arm's clock follows the wall clock; when the simulation falls more than ``_MAX_LAG``
        behind (the process did not get the CPU), the clock slips by the excess instead of
        catching up in a burst (``EmulatorStats.time_slipped``). The cyclic garbage collector runs
        only young-generation collections, once a second, while serving (a full collection can
        take tens of milliseconds).
        """
        from drake_cable.systems.hardware import LoopCpu

        previous_cpus = previous_nice = None
        if self.background:
            previous_cpus = LoopCpu.pin()
            previous_nice = _lower_priority()
        gc_enabled = gc.isenabled()  # only young collections, once a second (see _serve)
        gc.disable()
        try:
            return self._serve(duration)
        finally:
            if gc_enabled:
                gc.enable()
            LoopCpu.restore(previous_cpus)
            _restore_priority(previous_nice)

    def _serve(self, duration: float | None) -> EmulatorStats:
        cfg = self.config
        h = cfg.time_step
        status_period = 1.0 / cfg.status_rate_hz
        self._stop.clear()
        t0 = time.monotonic()
        wall0, cpu0 = t0, time.thread_time()
        next_status = 0.0
        next_gc = time.monotonic() + 1.0
        stats = self.stats
        while not self._stop.is_set():
            now = time.monotonic() - t0
            if duration is not None and now >= duration:
                break
            if time.monotonic() >= next_gc:  # a young collection takes well under a millisecond
                gc.collect(0)
                next_gc += 1.0
            behind = now - self._steps * h
            stats.lag_max = max(stats.lag_max, behind)
            if behind > _MAX_LAG:
                t0 += behind - _MAX_LAG
                stats.time_slipped += behind - _MAX_LAG
                now -= behind - _MAX_LAG
            target = math.floor(now / h + 1e-9)
            if target > self._steps:  # simulate up to now, then apply what arrived
                self._steps = target
                self.simulator.AdvanceTo(self._steps * h)
            self._poll_commands(now)
            if now >= next_status:
                self._status_tick(now)
                next_status += status_period
                if next_status <= now:  # fell behind: skip the missed samples
                    next_status = now + status_period
            self._flush_delayed(now)
            # Sleep until the next status; a command wakes the loop early (file descriptor or the
            # in-process link's event), other links are polled every millisecond.
            wake = next_status
            if self._fd is None and self._incoming is None:
                wake = min(wake, now + _POLL_PERIOD)
            if self._delayed:
                wake = min(wake, self._delayed[0][0])
            timeout = wake - (time.monotonic() - t0)
            if timeout > 0:
                self._wait(timeout)
            stats.served = time.monotonic() - wall0
            stats.cpu_time = time.thread_time() - cpu0
        return self.stats

    def _wait(self, timeout: float) -> None:
        """Sleep ≤ ``timeout`` [s], waking early when a command arrives (file descriptor readable,
        or the in-process link's ``incoming`` event)."""
        if self._fd is None:
            if self._incoming is not None:
                self._incoming.wait(timeout)
                self._incoming.clear()
            else:
                self._stop.wait(timeout)
            return
        try:
            readable, _, _ = select.select([self._fd], [], [], timeout)
        except (OSError, ValueError):
            readable = None
        if readable is None or (readable and self._port_in_waiting() == 0):
            # A pty master whose other end is closed reads as "readable" forever: do not spin.
            self._stop.wait(timeout)

    def _port_in_waiting(self) -> int:
        port = getattr(getattr(self.transport, "inner", self.transport), "port", None)
        try:
            return int(port.in_waiting)
        except Exception:  # noqa: BLE001
            return 0

    def start(self) -> ArmEmulator:
        """Run :meth:`serve` in a daemon thread; returns self."""
        if self._thread is not None and self._thread.is_alive():
            raise RuntimeError("the emulator is already running")
        self._thread = threading.Thread(target=self.serve, name="drake-cable-arm-emulator", daemon=True)
        self._thread.start()
        return self

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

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
