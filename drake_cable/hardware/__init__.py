"""Hardware link of drake-cable: the command/status messages and their LCM and serial transports.

* :mod:`~drake_cable.hardware.messages`: :class:`CableCommand` (controller → arm) and
  :class:`ArmStatus` (arm → controller), their serial payload encoding and LCM conversions.
* :mod:`~drake_cable.hardware.serial_framing`: framing version 1 (marker, version, type, length,
  payload, CRC-16/CCITT-FALSE) and the streaming :class:`FrameDecoder`.
* :mod:`~drake_cable.hardware.transport`: :class:`Transport` with :class:`LcmTransport` and
  :class:`SerialTransport`, plus pty helpers for emulators and tests.

The wire formats are specified in ``docs/hardware_protocol.md``.
"""

from drake_cable.hardware.messages import (
    FAULT_EMERGENCY_STOP,
    FAULT_MOTOR,
    FAULT_TENSION_LIMIT,
    MAX_PAYLOAD,
    ArmStatus,
    CableCommand,
    command_from_lcm,
    command_to_lcm,
    status_from_lcm,
    status_to_lcm,
)
from drake_cable.hardware.serial_framing import (
    FRAMING_VERSION,
    MSG_ARM_STATUS,
    MSG_CABLE_COMMAND,
    REJECT_REASONS,
    FrameDecoder,
    crc16_ccitt_false,
    encode_frame,
)
from drake_cable.hardware.transport import (
    DEFAULT_BAUDRATE,
    DEFAULT_COMMAND_CHANNEL,
    DEFAULT_STATUS_CHANNEL,
    FdPort,
    LcmTransport,
    SerialTransport,
    Transport,
    open_pty_pair,
    open_serial_transport,
)

__all__ = [
    "DEFAULT_BAUDRATE",
    "DEFAULT_COMMAND_CHANNEL",
    "DEFAULT_STATUS_CHANNEL",
    "FAULT_EMERGENCY_STOP",
    "FAULT_MOTOR",
    "FAULT_TENSION_LIMIT",
    "FRAMING_VERSION",
    "MAX_PAYLOAD",
    "MSG_ARM_STATUS",
    "MSG_CABLE_COMMAND",
    "REJECT_REASONS",
    "ArmStatus",
    "CableCommand",
    "FdPort",
    "FrameDecoder",
    "LcmTransport",
    "SerialTransport",
    "Transport",
    "command_from_lcm",
    "command_to_lcm",
    "crc16_ccitt_false",
    "encode_frame",
    "open_pty_pair",
    "open_serial_transport",
    "status_from_lcm",
    "status_to_lcm",
]
