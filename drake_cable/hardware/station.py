"""Hardware mode's plumbing: open the link a scenario describes, build the hardware diagram, and
pair a controller with an emulated arm in one process.

* :func:`open_transport`: the controller (or arm) side of ``scenario.hardware``'s link, with errors
  that name the setting (:class:`HardwareError`) instead of tracebacks from pyserial or LCM.
* :func:`build_hardware_diagram`: trajectory source → reactive controller →
  :class:`~drake_cable.systems.hardware.HardwareInterface` → forward-kinematics estimator →
  controller; no plant. ``build_diagram`` dispatches here for ``mode: hardware``.
* :func:`memq_link`, :func:`pty_link`: both ends of an in-process link (one shared ``memq://``
  ``DrakeLcm``, or a pseudo-terminal), and :class:`EmulatedArm` / :func:`emulated_arm`: an
  :class:`~drake_cable.hardware.emulator.ArmEmulator` thread on the arm end.
* :func:`run_with_emulator`: one hardware run against an in-process emulated arm.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_cable.errors import DrakeCableError, ScenarioError
from drake_cable.hardware.transport import (
    FdPort,
    LcmTransport,
    SerialTransport,
    Transport,
    open_pty_pair,
    open_serial_transport,
)

__all__ = [
    "EmulatedArm",
    "HardwareError",
    "LockedTransport",
    "build_hardware_diagram",
    "emulated_arm",
    "memq_link",
    "open_transport",
    "pty_link",
    "run_with_emulator",
]


class HardwareError(DrakeCableError):
    """The link to the arm cannot be opened or used (bad device path, unreachable LCM URL, …)."""


class LockedTransport(Transport):
    """``inner``'s ``send``/``receive``/``close`` under ``lock``.

    Two ends of one ``memq://`` ``DrakeLcm`` used from two threads (controller and emulator) share
    one lock, so the ``DrakeLcm`` is never entered by both at once. ``incoming`` is set whenever the
    peer end (``peer``) sends: a thread can wait on it instead of polling (LCM has no file
    descriptor to wait on).
    """

    def __init__(self, inner: Transport, lock: threading.Lock):
        super().__init__(inner.role)
        self.inner = inner
        self.lock = lock
        self.incoming = threading.Event()
        self.peer: LockedTransport | None = None

    def send(self, msg) -> None:
        with self.lock:
            self.inner.send(msg)
        if self.peer is not None:
            self.peer.incoming.set()

    def receive(self) -> list:
        with self.lock:
            return self.inner.receive()

    def close(self) -> None:
        with self.lock:
            self.inner.close()
        self._closed = True

    @property
    def closed(self) -> bool:
        return self.inner.closed

    @property
    def rejected(self) -> dict[str, int]:
        return self.inner.rejected


def _describe(hw) -> str:
    return f"LCM {hw.lcm_url}" if hw.transport == "lcm" else f"serial {hw.serial_port}"


def open_transport(hw, role: str = "controller", *, lcm=None) -> Transport:
    """One end of the link ``hw`` (a :class:`~drake_cable.hardware.config.HardwareConfig`) describes.

    ``lcm``: a ``DrakeLcm`` to use instead of opening ``hw.lcm_url`` (LCM only). Raises
    :class:`HardwareError` naming the setting when the link cannot be opened.
    """
    if hw.transport == "lcm":
        if lcm is None and not hw.lcm_url:
            raise HardwareError("hardware.lcm_url: empty (an empty URL would mean LCM's default network)")
        try:
            return LcmTransport(
                lcm if lcm is not None else hw.lcm_url,
                role,
                command_channel=hw.command_channel,
                status_channel=hw.status_channel,
            )
        except (RuntimeError, ValueError) as exc:
            raise HardwareError(f"hardware.lcm_url: cannot open LCM {hw.lcm_url!r}: {exc}") from None
    if hw.transport == "serial":
        path = hw.serial_port
        if not path:
            raise HardwareError(
                "hardware.serial_port: no serial device given (e.g. /dev/ttyUSB0, or --serial-port)"
            )
        if not Path(path).exists():
            raise HardwareError(f"hardware.serial_port: {path}: no such device")
        import serial

        try:
            return open_serial_transport(path, role, baudrate=hw.baudrate)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise HardwareError(
                f"hardware.serial_port: cannot open {path} at {hw.baudrate} baud: {exc}"
            ) from None
    raise HardwareError(f"hardware.transport: unknown transport {hw.transport!r} (lcm, serial)")


def memq_link(hw, lcm=None) -> tuple[LockedTransport, LockedTransport]:
    """(controller end, arm end) over one in-process ``DrakeLcm("memq://")`` (or ``lcm``) with
    ``hw``'s channels, sharing one lock."""
    from pydrake.lcm import DrakeLcm

    lcm = DrakeLcm("memq://") if lcm is None else lcm
    lock = threading.Lock()
    channels = {"command_channel": hw.command_channel, "status_channel": hw.status_channel}
    controller = LockedTransport(LcmTransport(lcm, "controller", **channels), lock)
    arm = LockedTransport(LcmTransport(lcm, "arm", **channels), lock)
    controller.peer, arm.peer = arm, controller
    return controller, arm


def pty_link(hw) -> tuple[SerialTransport, SerialTransport, str]:
    """(controller end, arm end, device path) over a fresh pseudo-terminal: the arm holds the master
    (:class:`~drake_cable.hardware.transport.FdPort`), the controller opens the slave with pyserial."""
    master, path = open_pty_pair()
    arm = SerialTransport(FdPort(master, write_timeout=0.002), "arm")
    try:
        controller = open_serial_transport(path, "controller", baudrate=hw.baudrate)
    except BaseException:
        arm.close()
        raise
    return controller, arm, path


# ------------------------------------------------------------------------------ diagram


def build_hardware_diagram(scenario, *, transport=None, lcm=None):
    """The hardware-mode diagram of ``scenario`` (see the module docstring).

    ``transport``: the controller end of a link to use (not closed by the diagram); ``lcm``: a
    ``DrakeLcm`` to open the LCM link on; else the link of ``scenario.hardware`` is opened (and closed
    by ``CableRobotDiagram.close()``).

    Loggers (one sample per tick): ``reference``, ``state`` and ``estimate`` (the estimator's
    [q; q̇], model order), ``actuation``, ``diagnostics``, ``estimator``, ``hardware_status``,
    ``measured_lengths``, ``measured_tensions``, ``commanded_lengths``.
    """
    from drake_cable import diagram as dg
    from drake_cable.model.robot import load_robot
    from drake_cable.systems.hardware import HardwareInterface

    robot = load_robot(scenario.robot_path())
    q0 = dg._check_q0(scenario, robot)
    trajectory = dg.make_trajectory(scenario.trajectory, robot, q0)
    hw = scenario.hardware
    builder = DiagramBuilder()
    controller, source = dg._add_controller(builder, scenario, robot, q0, trajectory)
    period = controller.period
    estimator = dg._add_estimator(builder, scenario, robot, q0, period)
    owns = transport is None
    if transport is None:
        transport = open_transport(hw, "controller", lcm=lcm)
    try:
        interface = HardwareInterface(
            robot, transport, period, hw, q_initial=q0, known=estimator.fk.known, owns_transport=owns
        )
    except ValueError as exc:
        if owns:
            transport.close()
        raise ScenarioError(f"{scenario.source or scenario.name}: hardware: {exc}") from None
    interface.set_name("hardware")
    builder.AddSystem(interface)
    estimate = estimator.GetOutputPort("state_estimate")
    builder.Connect(interface.GetOutputPort("lengths"), estimator.GetInputPort("lengths"))
    if len(estimator.fk.known):
        builder.Connect(interface.GetOutputPort("encoders"), estimator.GetInputPort("encoders"))
    builder.Connect(estimate, controller.GetInputPort("state_estimate"))
    builder.Connect(estimate, interface.GetInputPort("state_estimate"))
    builder.Connect(source.get_output_port(), controller.GetInputPort("reference"))
    builder.Connect(controller.GetOutputPort("actuation"), interface.GetInputPort("actuation"))
    estimate_log = LogVectorOutput(estimate, builder, period)
    loggers = {
        "reference": LogVectorOutput(source.get_output_port(), builder, period),
        "state": estimate_log,  # no plant: the state is the estimate
        "estimate": estimate_log,
        "actuation": LogVectorOutput(controller.GetOutputPort("actuation"), builder, period),
        "diagnostics": LogVectorOutput(controller.GetOutputPort("diagnostics"), builder, period),
        "estimator": LogVectorOutput(estimator.GetOutputPort("diagnostics"), builder, period),
        "hardware_status": LogVectorOutput(interface.GetOutputPort("status"), builder, period),
        "measured_lengths": LogVectorOutput(interface.GetOutputPort("lengths"), builder, period),
        "measured_tensions": LogVectorOutput(interface.GetOutputPort("tensions"), builder, period),
        "commanded_lengths": LogVectorOutput(interface.GetOutputPort("commanded_lengths"), builder, period),
    }
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.set_target_realtime_rate(hw.realtime_rate)
    initial = simulator.get_mutable_context().Clone()
    built = dg.CableRobotDiagram(
        scenario,
        robot,
        trajectory,
        q0,
        diagram,
        None,
        controller,
        source,
        simulator,
        loggers,
        initial,
        estimator,
        interface,
    )
    built.reset()
    return built


# ------------------------------------------------------------------------------ emulated arm


@dataclass
class EmulatedArm:
    """An :class:`~drake_cable.hardware.emulator.ArmEmulator` thread and the controller end of its link.

    Attributes:
        emulator: the running emulator.
        transport: the controller end, for ``build_diagram(scenario, transport=...)``.
        via: ``"lcm"`` (in-process ``memq://``) or ``"serial"`` (a pseudo-terminal).
        device: the pty's slave path (serial), else "".
    """

    emulator: object
    transport: Transport
    via: str
    device: str = ""

    def stop(self) -> None:
        """Stop the emulator (the arm stops answering; the links stay open)."""
        self.emulator.stop()

    def close(self) -> None:
        self.emulator.stop()
        for t in (self.transport, self.emulator.transport):
            if not t.closed:
                t.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def emulated_arm(scenario, via: str = "lcm", *, config=None, start: bool = True) -> EmulatedArm:
    """An emulated arm for ``scenario`` (its robot at q_initial, ``config`` or
    ``scenario.hardware.emulator``) on a fresh in-process link, started in a thread."""
    from drake_cable.hardware.emulator import ArmEmulator

    hw = scenario.hardware
    if via == "lcm":
        controller, arm = memq_link(hw)
        device = ""
    elif via == "serial":
        controller, arm, device = pty_link(hw)
    else:
        raise ValueError(f"via: must be 'lcm' or 'serial', got {via!r}")
    try:
        emulator = ArmEmulator.from_scenario(scenario, arm, config=config, background=hw.pin_threads)
    except BaseException:
        controller.close()
        arm.close()
        raise
    if start:
        emulator.start()
    return EmulatedArm(emulator, controller, via, device)


def run_with_emulator(
    scenario, out_dir=None, *, via: str = "lcm", config=None, progress: bool = False, animation: bool = True
) -> tuple:
    """Run the hardware scenario against an in-process emulated arm; returns ``(RunResult,
    EmulatorStats)``. The summary gets an ``emulator`` section (its counters). With ``out_dir`` the
    run's outputs are written as by ``run_scenario``."""
    from drake_cable.diagram import build_diagram
    from drake_cable.runner import simulate, write_run

    if scenario.mode != "hardware":
        scenario = scenario.replace(mode="hardware")
    with emulated_arm(scenario, via, config=config, start=False) as arm:
        built = build_diagram(scenario, transport=arm.transport)
        arm.emulator.start()  # after the build: the link carries no backlog
        try:
            result = simulate(built, progress=progress)
        finally:
            built.close()
            arm.stop()
        stats = arm.emulator.stats
    result.summary["emulator"] = {
        k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in vars(stats).items()
    }
    if out_dir is not None:
        write_run(result, out_dir, scenario, built.robot, animation=animation)
    return result, stats
