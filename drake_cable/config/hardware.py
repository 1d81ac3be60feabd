"""Settings of hardware mode: :class:`HardwareConfig` (the scenario's ``hardware`` section) and
:class:`EmulatorConfig` (the emulated arm, ``hardware.emulator``).

Both are plain dataclasses loaded by ``pydrake.common.yaml.yaml_load_typed`` (this module must
therefore not use ``from __future__ import annotations``); the LCM link is Drake's own
:class:`pydrake.lcm.DrakeLcmParams` (``hardware.lcm``). ``problems()`` lists what is wrong as
``(field, reason)`` pairs; the scenario check prefixes them with ``hardware.``.

Units SI: seconds, metres, newtons; rates in Hz.
"""

from dataclasses import dataclass, field

from pydrake.lcm import DrakeLcmParams

from drake_cable.config.checks import finite, integer, positive
from drake_cable.files.text import describe

__all__ = [
    "DEFAULT_BAUDRATE",
    "DEFAULT_COMMAND_CHANNEL",
    "DEFAULT_STATUS_CHANNEL",
    "TRANSPORTS",
    "EmulatorConfig",
    "HardwareConfig",
]

#: Values of ``HardwareConfig.transport``.
TRANSPORTS = ("lcm", "serial")
DEFAULT_COMMAND_CHANNEL = "DRAKE_CABLE_COMMAND"
DEFAULT_STATUS_CHANNEL = "DRAKE_CABLE_STATUS"
DEFAULT_BAUDRATE = 1_000_000


def _default_lcm() -> DrakeLcmParams:
    """``memq://``: LCM inside one process (an emulated arm in a thread, tests); a lab sets its
    own URL, e.g. ``udpm://239.255.76.67:7667?ttl=0``."""
    return DrakeLcmParams(lcm_url="memq://")


@dataclass
class EmulatorConfig:
    """The emulated arm (``drake-cable emulate``, ``drake-cable run --emulate``).

    The arm is the robot's Drake plant driven by position-controlled winches: each winch length
    l_w follows the commanded length with a first-order lag, and each cable pulls with

        f = clip(f_ff + k (l(q) − l_w) + c (l̇(q) − l̇_w), 0, tension_limit)

    (f_ff the command's feed-forward tension). See ``docs/hardware_mode.md``.

    Attributes:
        status_rate_hz: status messages per second [Hz] (the protocol asks for 200 Hz – 1 kHz).
        time_step: step of the emulated (discrete) plant and winches [s] (≤ 1 ms).
        winch_time_constant: first-order lag of the winch position loop [s] (> 0).
        cable_stiffness: k [N/m]; 2e4 N/m stretches a BMArm cable ~1 mm per 20 N of tension error.
        cable_damping: c [N·s/m].
        tension_limit: largest tension a cable takes [N]; reaching it sets ``FAULT_TENSION_LIMIT``.
        length_resolution: encoder quantisation of the winch lengths [m] (0: none).
        joint_resolution: joint-encoder quantisation [rad or m] (0: none).
        joint_friction: viscous friction on every joint [N·m·s/rad or N·s/m] (0: none).
        load_cells: report the cable tensions in the status messages.
        command_timeout: the arm's own watchdog: with no valid command for this long it holds its
            lengths [s] (0: off).
        drop_probability: probability that a status message is not sent (fault injection).
        added_delay: extra latency of every status message [s] (fault injection).
        corrupt_probability: probability that a status frame is sent with a damaged byte (fault
            injection; the controller must reject and count it).
        stop_after: stop answering this many seconds after the first command (0: never; fault
            injection: the arm dies in operation).
        seed: seed of the fault-injection random numbers.
    """

    status_rate_hz: float = 1000.0
    time_step: float = 1e-3
    winch_time_constant: float = 0.001
    cable_stiffness: float = 2.0e4
    cable_damping: float = 100.0
    tension_limit: float = 200.0
    length_resolution: float = 1e-5
    joint_resolution: float = 1e-4
    joint_friction: float = 0.0
    load_cells: bool = True
    command_timeout: float = 0.05
    drop_probability: float = 0.0
    added_delay: float = 0.0
    corrupt_probability: float = 0.0
    stop_after: float = 0.0
    seed: int = 0


@dataclass
class HardwareConfig:
    """Hardware mode: the link to the arm, the loop's event timing, the watchdog and the limits.

    Attributes:
        transport: ``"lcm"`` or ``"serial"``.
        lcm: Drake's LCM settings (``transport: lcm``): ``lcm_url`` (default ``memq://``, which only
            works inside one process; a lab sets its own, e.g. ``udpm://239.255.76.67:7667?ttl=0``),
            ``channel_suffix``, ``defer_initialization``.
        command_channel, status_channel: the LCM channels.
        serial_port: the serial device (``transport: serial``), e.g. ``/dev/ttyUSB0``.
        baudrate: serial line rate [baud].
        watchdog_periods: the watchdog trips when no valid status arrived for this many control
            periods; the controller then sends hold commands and the run ends as a failure.
        connect_timeout: how long a run waits for the arm's first status [s].
        max_loop_lag: the loop protects its deadline: when it falls this far behind the wall
            clock (it did not get the CPU, or a tick took too long) the run ends as the failure
            "deadline" with hold commands, instead of running late [s].
        max_length_rate: largest commanded cable-length rate [m/s]; faster commands are clipped.
        realtime_rate: target real-time rate of the loop (1.0: wall clock; other values only for
            debugging, the arm runs in real time).
        receive_lead: the receive event runs this long before each control tick [s].
        send_delay: the send event runs this long after each control tick [s]. Short: the command
            leaves as soon as the tick is done (the tick's wall time then adds to it); the loop's
            delay (measurement → command → winch) costs phase margin at the hardware gains.
        forward_dynamics_substeps: RK4 substeps of the one-period forward-dynamics prediction (one
            RK4 step over 5 ms is within ~20 nm of Drake's plant in cable length for the BMArm).
        pin_threads: run the loop's Python threads (controller, link reader) on one CPU (the
            highest; an emulated arm in a child process takes the lowest): they share the
            interpreter lock, and handing it between cores costs more than the loop itself on small
            machines (Linux only; ignored elsewhere).
        realtime_priority: run the loop's threads at a real-time priority (SCHED_FIFO) where the OS
            grants it, else at a lower nice value where granted; the summary's ``loop_priority``
            says what the run got (see :mod:`drake_cable.realtime`).
        emulator: the emulated arm.
    """

    transport: str = "lcm"
    lcm: DrakeLcmParams = field(default_factory=_default_lcm)
    command_channel: str = DEFAULT_COMMAND_CHANNEL
    status_channel: str = DEFAULT_STATUS_CHANNEL
    serial_port: str = ""
    baudrate: int = DEFAULT_BAUDRATE
    watchdog_periods: int = 10
    connect_timeout: float = 2.0
    max_loop_lag: float = 0.05
    max_length_rate: float = 0.5
    realtime_rate: float = 1.0
    receive_lead: float = 0.0005
    send_delay: float = 0.0005
    forward_dynamics_substeps: int = 1
    pin_threads: bool = True
    realtime_priority: bool = True
    emulator: EmulatorConfig = field(default_factory=EmulatorConfig)

    def problems(self, period: float | None = None) -> list[tuple[str, str]]:
        """What is wrong as ``(field, reason)`` pairs; ``period`` [s] (the control period, hardware
        mode only) bounds ``receive_lead + send_delay``."""
        return _hardware_problems(self, period)


#: Ranges of the numeric settings: (field, low, high, low excluded) [units of the field].
_RANGES = (
    ("connect_timeout", 0.0, 3600.0, True),
    ("max_loop_lag", 0.0, 10.0, True),
    ("max_length_rate", 0.0, 100.0, True),
    ("realtime_rate", 0.01, 100.0, False),
    ("receive_lead", 0.0, 1.0, True),
    ("send_delay", 0.0, 1.0, True),
    ("emulator.status_rate_hz", 0.0, 10_000.0, True),
    ("emulator.time_step", 0.0, 1e-3, True),
    ("emulator.winch_time_constant", 0.0, 10.0, True),
    ("emulator.cable_stiffness", 0.0, 1e9, True),
    ("emulator.cable_damping", 0.0, 1e9, False),
    ("emulator.tension_limit", 0.0, 1e7, True),
    ("emulator.length_resolution", 0.0, 1.0, False),
    ("emulator.joint_resolution", 0.0, 1.0, False),
    ("emulator.joint_friction", 0.0, 1e6, False),
    ("emulator.command_timeout", 0.0, 3600.0, False),
    ("emulator.added_delay", 0.0, 10.0, False),
    ("emulator.stop_after", 0.0, 86_400.0, False),
    ("emulator.drop_probability", 0.0, 1.0, False),
    ("emulator.corrupt_probability", 0.0, 1.0, False),
)
#: Integer settings: (field, low, high).
_INTEGERS = (
    ("baudrate", 1, 100_000_000),
    ("watchdog_periods", 1, 100_000),
    ("forward_dynamics_substeps", 1, 100),
    ("emulator.seed", 0, 2**32 - 1),
)
_HINTS = {
    "receive_lead": " (0 would delay every measurement by a tick)",
    "realtime_rate": " (1.0 = wall clock)",
    "emulator.command_timeout": " (0: off)",
    "emulator.stop_after": " (0: never)",
}


def _value(hw, name: str):
    obj = hw
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def _hardware_problems(hw: "HardwareConfig", period: float | None = None) -> list[tuple[str, str]]:
    """What is wrong with ``hw`` as ``(field, reason)`` pairs (empty if nothing).

    ``period`` [s], the control period, bounds ``receive_lead + send_delay``.
    """
    problems = []

    def bad(name, reason):
        problems.append((name, reason))

    if hw.transport not in TRANSPORTS:
        bad("transport", f"must be one of {', '.join(TRANSPORTS)}, got {describe(hw.transport)}")
    if hw.transport == "lcm" and not hw.lcm.lcm_url:
        bad("lcm.lcm_url", "must be set for transport lcm (an empty URL would mean LCM's default network)")
    if not hw.command_channel or not hw.status_channel:
        bad("command_channel", "the LCM channel names must be non-empty")
    elif hw.command_channel == hw.status_channel:
        bad("status_channel", f"must differ from command_channel ({describe(hw.command_channel)})")
    for name, low, high in _INTEGERS:
        reason = integer(_value(hw, name), low, high)
        if reason:
            bad(name, reason)
    for name, low, high, strict in _RANGES:
        value = _value(hw, name)
        reason = (
            positive(value, high) if strict and low == 0.0 else finite(value, low, high, strict_low=strict)
        )
        if reason:
            bad(name, reason + _HINTS.get(name, ""))
    if (
        period is not None
        and not finite(hw.receive_lead, 0.0, 1.0, strict_low=True)
        and not finite(hw.send_delay, 0.0, 1.0, strict_low=True)
        and hw.receive_lead + hw.send_delay >= period
    ):
        bad(
            "send_delay",
            f"receive_lead + send_delay = {hw.receive_lead + hw.send_delay:g} s must be shorter than "
            f"the control period {period:g} s",
        )
    return problems
