"""`HardwareInterface`: the LeafSystem that takes the plant's place in hardware mode (TCST 2023 §IV.C).

It talks to a real or emulated arm through a :class:`~drake_cable.hardware.transport.Transport`
(controller side): it sends one :class:`~drake_cable.hardware.messages.CableCommand` per control
period and turns the arm's :class:`~drake_cable.hardware.messages.ArmStatus` messages into the same
signals the simulated sensors give, so the forward-kinematics estimator is wired as in simulation.

Inputs:
    ``actuation``: a* = [f; τ] (m+p), model order, the controller's output (held between ticks).
    ``state_estimate``: [q; q̇] (2n), model order, the estimator's output.
Outputs:
    ``lengths``: (m,) measured cable lengths [m] (winch encoders).
    ``encoders``: the estimator's known coordinates (the directly actuated joints) [rad or m].
    ``tensions``: (m,) load-cell tensions [N]; NaN when the arm has no load cells.
    ``status``: the vector named by :data:`HardwareStatus`.
    ``commanded_lengths``: (m,) the last length command sent [m].

Event timing, per control period T with ticks t_k = kT (distinct times, so no event reads another's
stale output and no one-tick delay appears):

* t_k − ``receive_lead``: **receive**. Of the statuses that arrived since the last receive, the
  newest valid one becomes the measurement; duplicates and out-of-order ones (seq not above the
  last accepted) and ones with the wrong sizes are rejected and counted (``statuses_rejected``).
  No valid status: ``periods_since_status`` + 1; at ``watchdog_periods`` the watchdog trips (latched).

* t_k: the controller's tick reads the estimate (computed on demand from the lengths received at
  t_k − lead); at the same time this system stores that same estimate (**sample**).
* t_k + ``send_delay``: **send**. From the sampled estimate and the controller's new a*, the robot's
  forward dynamics over one period gives l_cmd = s₁(q_{k+1})
  (:func:`~drake_cable.control.length_command.length_command`, RK4 on the ``CableRobot`` terms), limited in
  rate and with a* clipped to the actuation bounds, and ``CableCommand(utime, seq, lengths, tensions =
  f, efforts = τ, hold=False)`` is sent. Once the watchdog has tripped, hold commands with the last
  commanded lengths are sent instead.

The first measurement (t_0) comes from :meth:`HardwareInterface.connect`, which waits for the arm's
first status before a run. Everything that defines the run's numbers (measurement, sequence numbers,
counters, sampled state, last command) is discrete state in the context. The transport, a reader
thread that timestamps every arriving status, and the wall-clock timing records (send times, compute
times, latencies) are Python attributes: they are side effects of a real-time run, not state.

Events have side effects (they send and receive messages): a context is meant to be advanced once,
in real time (``Simulator.set_target_realtime_rate``), as the hardware run loop does.

**Lock-step** (a ``clock`` from :mod:`drake_cable.emulator.lockstep`, for an emulated arm): there is
no reader thread and no wall-clock pacing; each receive event first advances the arm to its own
time through the clock and then reads the link until the arm's status at that time is in. Arrival
times are then the statuses' arm times, so latencies and the send schedule are in simulated time,
and a run gives the same numbers on any machine.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.containers import namedview
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_cable.control.length_command import length_command
from drake_cable.hardware.link_reader import LinkReader, transport_fileno, wait_readable
from drake_cable.hardware.messages import ArmStatus, CableCommand
from drake_cable.systems.hardware_timing import HardwareTiming

__all__ = ["HARDWARE_STATUS_FIELDS", "HardwareInterface", "HardwareStatus"]

#: Names of the entries of the ``status`` output, in order.
HARDWARE_STATUS_FIELDS = (
    "watchdog",  # 1 once the watchdog tripped (latched), else 0
    "connected",  # 1 once a first valid status arrived
    "frames_rejected",  # corrupted or invalid frames/messages dropped by the transport
    "statuses_rejected",  # valid messages rejected here: duplicate / out of order / wrong sizes
    "periods_since_status",  # receive events since the last valid status
    "command_seq",  # seq of the last command sent (−1: none yet)
    "acknowledged_seq",  # command_seq of the newest accepted status (−1: none)
    "status_seq",  # seq of the newest accepted status (−1: none)
    "arm_fault",  # fault bits of the newest accepted status
    "commands_limited",  # commands changed by the rate limit or the actuation bounds
    "link_errors",  # send errors and receive errors (device gone, …)
    "hold_commands",  # hold commands sent
    "measurement_age",  # s, age of the newest status at the coming tick (estimated; NaN before one)
)
#: A named view of the ``status`` output (and of a trace's ``hardware_status`` columns, transposed).
HardwareStatus = namedview("HardwareStatus", HARDWARE_STATUS_FIELDS)

_NO_OFFSET = 1e300  # clock offset before the first status
#: [s] lock-step: longest wait for the arm's status once the clock has answered (it is in the
#: link's buffers by then; this only bounds a broken link).
_LOCKSTEP_READ_TIMEOUT = 30.0


class HardwareInterface(LeafSystem):
    """See the module docstring.

    Args:
        robot: the controller's robot model (forward dynamics and cable lengths).
        transport: the controller side of the link (``role="controller"``).
        period: control period T [s].
        config: the scenario's :class:`~drake_cable.config.hardware.HardwareConfig`.
        q_initial: (n,) the configuration assumed before the first status (model order).
        known: model indices of the estimator's known coordinates, which the arm reports as joint
            encoders (must be directly actuated coordinates); default ``robot.actuated_coordinates``.
        owns_transport: :meth:`close` closes the transport.
        clock: a lock-step clock (:mod:`drake_cable.emulator.lockstep`) of an emulated arm; None:
            real time.
    """

    def __init__(
        self,
        robot,
        transport,
        period: float,
        config,
        *,
        q_initial,
        known=None,
        owns_transport: bool = True,
        clock=None,
    ):
        super().__init__()
        if getattr(transport, "role", "controller") != "controller":
            raise ValueError(f"transport: must be the controller side, got role {transport.role!r}")
        self.robot = robot
        self.transport = transport
        self.owns_transport = owns_transport
        self.config = config
        self.arm_clock = clock
        self.period = float(period)
        if not self.period > 0:
            raise ValueError(f"period must be > 0, got {period}")
        lead, delay = float(config.receive_lead), float(config.send_delay)
        if not (lead > 0 and delay > 0 and lead + delay < self.period):
            raise ValueError(
                f"receive_lead ({lead}) and send_delay ({delay}) must be positive with a sum below the period ({self.period})"
            )
        n, m, p = robot.n, robot.m, robot.p
        self._n, self._m, self._p = n, m, p
        q0 = np.asarray(q_initial, dtype=float).reshape(-1)
        if q0.shape != (n,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"q_initial must be a finite vector of {n} entries")
        actuated = [int(i) for i in robot.actuated_coordinates]
        self.known = np.asarray(actuated if known is None else known, dtype=int).reshape(-1)
        missing = [int(c) for c in self.known if c not in actuated]
        if missing:
            raise ValueError(
                f"known coordinates {missing} are not directly actuated: the arm reports encoders only for {actuated}"
            )
        self._encoder_index = np.array([actuated.index(int(c)) for c in self.known], dtype=int)
        self._k = k = len(self.known)
        self._bounds = robot.actuation_bounds()
        l0 = robot.cable_lengths(q0)
        self._warm_up(q0, l0)
        self._actuation = self.DeclareVectorInputPort("actuation", m + p)
        self._state = self.DeclareVectorInputPort("state_estimate", 2 * n)
        self._meas = self.DeclareDiscreteState(np.concatenate([l0, q0[self.known], np.full(m, np.nan)]))
        status0 = HardwareStatus(np.zeros(len(HARDWARE_STATUS_FIELDS)))
        status0.command_seq = status0.acknowledged_seq = status0.status_seq = -1.0
        status0.measurement_age = np.nan
        self._status = self.DeclareDiscreteState(status0[:])
        self._cmd = self.DeclareDiscreteState(l0.copy())
        # [arm clock − wall clock offset estimate [s], from the least-delayed status]
        self._clock_offset = self.DeclareDiscreteState(np.array([_NO_OFFSET]))
        self._sample = self.DeclareDiscreteState(np.concatenate([q0, np.zeros(n)]))
        xd = {self.xd_ticket()}
        self.DeclareVectorOutputPort("lengths", BasicVector(m), self._calc_lengths, prerequisites_of_calc=xd)
        self.DeclareVectorOutputPort(
            "encoders", BasicVector(k), self._calc_encoders, prerequisites_of_calc=xd
        )
        self.DeclareVectorOutputPort(
            "tensions", BasicVector(m), self._calc_tensions, prerequisites_of_calc=xd
        )
        self.DeclareStateOutputPort("status", self._status)
        self.DeclareStateOutputPort("commanded_lengths", self._cmd)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, self.period - lead, self._receive)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._sample_state)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, delay, self._send)
        self.timing = HardwareTiming()
        #: the wall clock [s] (``time.perf_counter``; replaceable in tests)
        self.clock = time.perf_counter
        #: the first problem seen with a rejected status / the last link error (for messages)
        self.last_rejection: str | None = None
        self.link_error: str | None = None
        self._reader: LinkReader | None = None
        self._event_time = 0.0  # lock-step: the diagram time of the event being handled
        self._rejected_base = 0  # the transport's count at connect(): a run counts its own rejections

    @property
    def lockstep(self) -> bool:
        """Whether the arm runs on a lock-step clock (module docstring)."""
        return self.arm_clock is not None

    def _warm_up(self, q0: np.ndarray, l0: np.ndarray) -> None:
        """One command computation before the loop starts, so that its compiled kernels are loaded
        (a cold cache compiles them: seconds, far longer than a control period)."""
        a_min, a_max = self._bounds
        a = np.clip(np.zeros(self._m + self._p), np.nan_to_num(a_min), np.nan_to_num(a_max))
        length_command(
            self.robot,
            q0,
            np.zeros(self._n),
            a,
            self.period,
            previous_lengths=l0,
            max_length_rate=self.config.max_length_rate,
            substeps=self.config.forward_dynamics_substeps,
            bounds=self._bounds,
        )

    def _stamp(self) -> float:
        """The time of a timing record: wall clock in real time, diagram time in lock-step."""
        return self._event_time if self.lockstep else self.clock()

    # ------------------------------------------------------------------ outputs

    def _calc_lengths(self, context, output) -> None:
        output.SetFromVector(context.get_discrete_state(self._meas).get_value()[: self._m])

    def _calc_encoders(self, context, output) -> None:
        m, k = self._m, self._k
        output.SetFromVector(context.get_discrete_state(self._meas).get_value()[m : m + k])

    def _calc_tensions(self, context, output) -> None:
        m, k = self._m, self._k
        output.SetFromVector(context.get_discrete_state(self._meas).get_value()[m + k :])

    def status(self, context) -> np.ndarray:
        """The status vector in this system's ``context``, a :data:`HardwareStatus` view of a copy."""
        return HardwareStatus(context.get_discrete_state(self._status).get_value().copy())

    # ------------------------------------------------------------------ link

    def _check_status(self, msg, last_seq: float) -> str | None:
        if not isinstance(msg, ArmStatus):
            return f"not an ArmStatus ({type(msg).__name__})"
        if msg.seq <= last_seq:
            return f"seq {msg.seq} not above the last accepted {int(last_seq)} (duplicate or out of order)"
        if msg.num_cables != self._m:
            return f"{msg.num_cables} cable lengths, the model has {self._m} cables"
        if msg.num_joints != self._p:
            return f"{msg.num_joints} joint positions, the model has {self._p} directly actuated joints"
        return None

    def _receive_now(self) -> list:
        try:
            return self.transport.receive()
        except Exception as exc:  # noqa: BLE001 - recorded, the watchdog decides
            self.link_error = f"receive: {type(exc).__name__}: {exc}"
            return []

    def _arrivals(self, t: float, command_seq: int) -> list:
        """(arrival time, message) of everything that arrived for the receive event at ``t``."""
        if self.lockstep:
            return self._lockstep_arrivals(t, command_seq)
        if self._reader is not None:
            if self._reader.error and not self.link_error:
                self.link_error = f"receive: {self._reader.error}"
            return self._reader.drain()
        now = self.clock()
        return [(now, msg) for msg in self._receive_now()]

    def _lockstep_arrivals(self, t: float, command_seq: int) -> list:
        """Lock-step: advance the arm to ``t`` and read until its status at ``t`` is in; the
        arrival time of each status is its own arm time."""
        target = self.arm_clock.advance(t, command_seq)
        if target is None:
            error = getattr(self.arm_clock, "error", None)
            if error and not self.link_error:
                self.link_error = error
        fd = transport_fileno(self.transport)
        messages = []
        deadline = time.monotonic() + _LOCKSTEP_READ_TIMEOUT
        while True:
            messages += self._receive_now()
            if target is None or any(getattr(m, "seq", -1) >= target for m in messages):
                break
            if self.link_error or time.monotonic() >= deadline:
                self.link_error = self.link_error or f"lock-step: the arm's status {target} did not arrive"
                break
            wait_readable(self.transport, fd, 0.005)
        return [(getattr(m, "utime", 0) * 1e-6, m) for m in messages]

    def _accept(self, arrivals, status: np.ndarray, offset: np.ndarray):
        """The newest valid status of ``arrivals`` (updating ``status`` counters and the clock
        ``offset`` estimate), or None; its age at the coming tick goes to ``measurement_age``."""
        newest = None
        last_seq = status.status_seq
        for arrival, msg in arrivals:
            problem = self._check_status(msg, last_seq)
            if problem is not None:
                status.statuses_rejected += 1
                if self.last_rejection is None:
                    self.last_rejection = problem
                continue
            last_seq = msg.seq
            newest = msg
            self.timing.acknowledge(msg.command_seq, arrival)
            offset[0] = min(offset[0], arrival - msg.utime * 1e-6)  # the least-delayed arrival
        if newest is not None and offset[0] < _NO_OFFSET:
            age = self._stamp() + self.config.receive_lead - (newest.utime * 1e-6 + offset[0])
            status.measurement_age = age
        return newest

    def _store(self, msg: ArmStatus, meas: np.ndarray, status: np.ndarray) -> None:
        m, k = self._m, self._k
        meas[:m] = msg.lengths
        meas[m : m + k] = msg.joint_positions[self._encoder_index]
        meas[m + k :] = msg.tensions if msg.tensions is not None else np.nan
        status.status_seq = msg.seq
        status.acknowledged_seq = msg.command_seq
        status.arm_fault = msg.fault
        status.periods_since_status = 0.0
        status.connected = 1.0

    def connect(self, context, timeout: float | None = None) -> bool:
        """Wait (≤ ``timeout`` s, default ``connect_timeout``) for the arm's first valid status
        and store it as the t_0 measurement in ``context`` (this system's, mutable); in real time
        this starts the reader thread first. The last commanded lengths start at the measured
        ones. What arrived before this call (a backlog of old statuses, partial frames from a full
        buffer) is discarded and not counted. Returns whether a status came.
        """
        timeout = self.config.connect_timeout if timeout is None else float(timeout)
        self.timing.clear()
        self.last_rejection = None
        self.link_error = None
        self._event_time = 0.0
        self._receive_now()  # the backlog
        self._rejected_base = self.transport.frames_rejected
        if not self.lockstep and (self._reader is None or not self._reader.alive):
            self._reader = LinkReader(self.transport)
        xd = context.get_mutable_discrete_state()
        status = HardwareStatus(xd.get_vector(self._status).get_value().copy())
        meas = xd.get_vector(self._meas).get_value().copy()
        offset = np.array([_NO_OFFSET])
        if self.lockstep:
            newest = self._accept(self._lockstep_arrivals(0.0, -1), status, offset)
        else:
            deadline = time.perf_counter() + timeout
            newest = None
            while newest is None:
                newest = self._accept(self._arrivals(0.0, -1), status, offset)
                if newest is not None or time.perf_counter() >= deadline or self._reader.error:
                    break
                time.sleep(0.001)
        if newest is not None:
            self._store(newest, meas, status)
            xd.get_mutable_vector(self._meas).SetFromVector(meas)
            xd.get_mutable_vector(self._cmd).SetFromVector(meas[: self._m])
        xd.get_mutable_vector(self._clock_offset).SetFromVector(offset)
        status.frames_rejected = self.transport.frames_rejected - self._rejected_base
        xd.get_mutable_vector(self._status).SetFromVector(status[:])
        return newest is not None

    def disconnect(self) -> None:
        """Stop the reader thread (the transport stays open)."""
        if self._reader is not None:
            self._reader.stop()
            if self._reader.error and not self.link_error:
                self.link_error = f"receive: {self._reader.error}"
            self._reader = None

    def close(self) -> None:
        """Stop the reader and close the transport if this system owns it (and the clock)."""
        self.disconnect()
        if self.arm_clock is not None:
            self.arm_clock.close()
        if self.owns_transport and not self.transport.closed:
            self.transport.close()

    def _transmit(self, cmd: CableCommand, status: np.ndarray, t_start: float | None) -> None:
        """Send ``cmd``; record its timing unless ``t_start`` is None (an out-of-loop command)."""
        if t_start is not None:
            now = self._stamp()  # before send(): the ack may arrive before send() returns
            self.timing.send_times.append(now)
            self.timing.tick_starts.append(self._event_time - self.config.send_delay)
            self.timing.command_compute.append(time.perf_counter() - t_start)
            self.timing.unacknowledged.append((cmd.seq, now))
        try:
            self.transport.send(cmd)
        except Exception as exc:  # noqa: BLE001 - recorded, the watchdog decides
            status.link_errors += 1
            self.link_error = f"send: {type(exc).__name__}: {exc}"
        if t_start is not None:
            self.timing.send_done.append(self.clock())
        status.command_seq = cmd.seq
        if cmd.hold:
            status.hold_commands += 1

    def send_hold(self, context) -> None:
        """Send a hold command (the last commanded lengths, ``hold=True``) now, e.g. at the end of a
        run or on Ctrl-C; ``context`` is this system's (mutable) context. Not part of the loop's
        timing records. In lock-step the arm is then advanced one period, so that it applies it."""
        xd = context.get_mutable_discrete_state()
        status = HardwareStatus(xd.get_vector(self._status).get_value().copy())
        cmd = self._hold_command(context, status)
        self._transmit(cmd, status, None)
        xd.get_mutable_vector(self._status).SetFromVector(status[:])
        if self.lockstep:
            self.arm_clock.advance(max(context.get_time(), cmd.utime * 1e-6) + self.period, cmd.seq)

    def _hold_command(self, context, status) -> CableCommand:
        m = self._m
        lengths = context.get_discrete_state(self._cmd).get_value()
        if not np.all(np.isfinite(lengths)):
            lengths = context.get_discrete_state(self._meas).get_value()[:m]
        a_min, a_max = self._bounds
        a = self._actuation.Eval(context) if self._actuation.HasValue(context) else a_min
        a = np.clip(np.nan_to_num(a, posinf=0.0, neginf=0.0), np.nan_to_num(a_min), np.nan_to_num(a_max))
        return CableCommand(
            utime=int(round(context.get_time() * 1e6)),
            seq=int(status.command_seq) + 1,
            lengths=lengths,
            tensions=a[:m],
            efforts=a[m:],
            hold=True,
        )

    # ------------------------------------------------------------------ events

    def _receive(self, context, discrete_state) -> None:
        self._event_time = context.get_time()
        status = HardwareStatus(discrete_state.get_vector(self._status).get_value().copy())
        meas = discrete_state.get_vector(self._meas).get_value().copy()
        offset = discrete_state.get_vector(self._clock_offset).get_value().copy()
        arrivals = self._arrivals(self._event_time, int(status.command_seq))
        newest = self._accept(arrivals, status, offset)
        if newest is not None:
            self._store(newest, meas, status)
            discrete_state.get_mutable_vector(self._meas).SetFromVector(meas)
        else:
            status.periods_since_status += 1.0
        discrete_state.get_mutable_vector(self._clock_offset).SetFromVector(offset)
        if status.periods_since_status >= self.config.watchdog_periods:
            status.watchdog = 1.0
        status.frames_rejected = self.transport.frames_rejected - self._rejected_base
        discrete_state.get_mutable_vector(self._status).SetFromVector(status[:])

    def _sample_state(self, context, discrete_state) -> None:
        discrete_state.get_mutable_vector(self._sample).SetFromVector(self._state.Eval(context))

    def _send(self, context, discrete_state) -> None:
        t_start = time.perf_counter()
        self._event_time = context.get_time()
        status = HardwareStatus(discrete_state.get_vector(self._status).get_value().copy())
        if status.watchdog >= 0.5:
            cmd = self._hold_command(context, status)
        else:
            n = self._n
            x = context.get_discrete_state(self._sample).get_value()
            previous = context.get_discrete_state(self._cmd).get_value()
            try:
                command = length_command(
                    self.robot,
                    x[:n],
                    x[n:],
                    self._actuation.Eval(context),
                    self.period,
                    previous_lengths=previous,
                    max_length_rate=self.config.max_length_rate,
                    substeps=self.config.forward_dynamics_substeps,
                    bounds=self._bounds,
                )
                cmd = CableCommand(
                    utime=int(round(context.get_time() * 1e6)),
                    seq=int(status.command_seq) + 1,
                    lengths=command.lengths,
                    tensions=command.tensions,
                    efforts=command.efforts,
                    hold=False,
                )
            except Exception as exc:  # noqa: BLE001 - never send a broken command: hold instead
                self.link_error = self.link_error or f"command: {type(exc).__name__}: {exc}"
                cmd = self._hold_command(context, status)
            else:
                if command.limited:
                    status.commands_limited += 1
                discrete_state.get_mutable_vector(self._cmd).SetFromVector(cmd.lengths)
        self._transmit(cmd, status, t_start)
        discrete_state.get_mutable_vector(self._status).SetFromVector(status[:])
