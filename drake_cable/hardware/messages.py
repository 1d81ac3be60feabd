"""The two hardware messages: :class:`CableCommand` (controller → arm) and :class:`ArmStatus` (arm → controller).

Both are validated dataclasses (a bad field raises ``ValueError`` whose message starts with the field
name). Arrays are stored as 1-D float64 copies.

Two encodings:

* ``encode()`` / ``decode()``: the **serial payload** of framing version 1 (little-endian header
  integers, then float32 arrays). Byte layout (offsets in bytes; see ``docs/hardware_protocol.md``)::

      CableCommand (24 + 4·(2m + p) bytes)      ArmStatus (36 + 4·(m + p + t) bytes, t = m or 0)
       0  int64   utime                          0  int64   utime
       8  int64   seq                            8  int64   seq
      16  uint16  m                             16  int64   command_seq
      18  uint16  p                             24  uint16  m
      20  uint32  flags (bit 0 = hold)          26  uint16  p
      24  float32 lengths[m]                    28  uint32  fault
          float32 tensions[m]                   32  uint32  flags (bit 0 = has tensions)
          float32 efforts[p]                    36  float32 lengths[m]
                                                    float32 joint_positions[p]
                                                    float32 tensions[m]  (only if bit 0 set)

  Flag bits other than bit 0 are reserved: sent as 0, a payload with one set is rejected.

* :func:`command_to_lcm` / :func:`command_from_lcm` / :func:`status_to_lcm` / :func:`status_from_lcm`:
  conversion to and from the generated LCM types ``drake_cable_lcm.cable_command_t`` and
  ``drake_cable_lcm.arm_status_t`` (float64 arrays, so the LCM round trip is exact).

Equality (``==``) compares the header fields exactly and the arrays after the float32 round trip of
the serial payload, so ``CableCommand.decode(cmd.encode()) == cmd`` holds; NaN tensions compare
equal to NaN.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from drake_cable.hardware.lcmtypes.drake_cable_lcm import arm_status_t, cable_command_t

__all__ = [
    "FAULT_EMERGENCY_STOP",
    "FAULT_MOTOR",
    "FAULT_TENSION_LIMIT",
    "MAX_PAYLOAD",
    "ArmStatus",
    "CableCommand",
    "command_from_lcm",
    "command_to_lcm",
    "status_from_lcm",
    "status_to_lcm",
]

#: ``ArmStatus.fault`` bits.
FAULT_MOTOR = 1
FAULT_TENSION_LIMIT = 2
FAULT_EMERGENCY_STOP = 4

#: Largest serial payload [bytes] (framing version 1).
MAX_PAYLOAD = 4096

_INT64_MIN = -(2**63)
_INT64_MAX = 2**63 - 1
_INT32_MAX = 2**31 - 1
_UINT16_MAX = 2**16 - 1

_COMMAND_HEADER = struct.Struct("<qqHHI")  # utime, seq, m, p, flags
_STATUS_HEADER = struct.Struct("<qqqHHII")  # utime, seq, command_seq, m, p, fault, flags
_HOLD = 1
_HAS_TENSIONS = 1


def _check_int(name: str, value, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: must be an integer, got {type(value).__name__}")
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError(f"{name}: {value} is outside [{lo}, {hi}]")
    return value


def _check_array(name: str, value, size: int | None = None, allow_nan: bool = False) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: not a numeric array ({exc})") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: must be 1-D, got shape {arr.shape}")
    if size is not None and arr.size != size:
        raise ValueError(f"{name}: length {arr.size}, expected {size}")
    if np.isinf(arr).any():
        raise ValueError(f"{name}: contains inf")
    if not allow_nan and np.isnan(arr).any():
        raise ValueError(f"{name}: contains NaN")
    if arr.size and np.nanmax(np.abs(arr), initial=0.0) > np.finfo(np.float32).max:
        raise ValueError(f"{name}: value out of float32 range")
    return arr


def _f32_equal(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return np.array_equal(a.astype(np.float32), b.astype(np.float32), equal_nan=True)


def _unpack_floats(payload: bytes, offset: int, count: int) -> tuple[np.ndarray, int]:
    end = offset + 4 * count
    arr = np.frombuffer(payload, dtype="<f4", count=count, offset=offset).astype(np.float64)
    return arr, end


@dataclass(eq=False)
class CableCommand:
    """Cable-length command, controller → arm.

    Attributes:
        utime: controller clock [µs] (int64).
        seq: command sequence number, +1 per command (0 … 2⁶³−1).
        lengths: (m,) cable length commands [m], m ≥ 1, finite.
        tensions: (m,) feed-forward cable tensions [N], finite.
        efforts: (p,) joint effort commands [N or N·m], p ≥ 0 (may be empty), finite.
        hold: True: hold the current lengths (final / safe-stop command).
    """

    utime: int
    seq: int
    lengths: np.ndarray
    tensions: np.ndarray
    efforts: np.ndarray
    hold: bool = False

    def __post_init__(self):
        self.utime = _check_int("utime", self.utime, _INT64_MIN, _INT64_MAX)
        self.seq = _check_int("seq", self.seq, 0, _INT64_MAX)
        self.lengths = _check_array("lengths", self.lengths)
        m = self.lengths.size
        if m < 1:
            raise ValueError("lengths: must have at least one cable")
        if m > _UINT16_MAX:
            raise ValueError(f"lengths: {m} cables, at most {_UINT16_MAX}")
        self.tensions = _check_array("tensions", self.tensions, m)
        self.efforts = _check_array("efforts", self.efforts)
        if self.efforts.size > _UINT16_MAX:
            raise ValueError(f"efforts: {self.efforts.size} joints, at most {_UINT16_MAX}")
        if not isinstance(self.hold, (bool, np.bool_)):
            raise ValueError(f"hold: must be a bool, got {type(self.hold).__name__}")
        self.hold = bool(self.hold)

    @property
    def num_cables(self) -> int:
        return self.lengths.size

    @property
    def num_joints(self) -> int:
        return self.efforts.size

    def __eq__(self, other):
        if not isinstance(other, CableCommand):
            return NotImplemented
        return (
            self.utime == other.utime
            and self.seq == other.seq
            and self.hold == other.hold
            and _f32_equal(self.lengths, other.lengths)
            and _f32_equal(self.tensions, other.tensions)
            and _f32_equal(self.efforts, other.efforts)
        )

    __hash__ = None  # mutable

    def encode(self) -> bytes:
        """The serial payload (framing version 1), little-endian."""
        header = _COMMAND_HEADER.pack(
            self.utime, self.seq, self.num_cables, self.num_joints, _HOLD if self.hold else 0
        )
        body = np.concatenate([self.lengths, self.tensions, self.efforts]).astype("<f4").tobytes()
        return header + body

    @classmethod
    def decode(cls, payload: bytes) -> CableCommand:
        """Parse a serial payload; raises ``ValueError`` if it is malformed."""
        payload = bytes(payload)
        if len(payload) < _COMMAND_HEADER.size:
            raise ValueError(
                f"payload: {len(payload)} bytes, shorter than the {_COMMAND_HEADER.size}-byte header"
            )
        utime, seq, m, p, flags = _COMMAND_HEADER.unpack_from(payload)
        expected = _COMMAND_HEADER.size + 4 * (2 * m + p)
        if len(payload) != expected:
            raise ValueError(f"payload: {len(payload)} bytes, expected {expected} for m={m}, p={p}")
        if flags & ~_HOLD:
            raise ValueError(f"flags: reserved bits set (0x{flags:08x})")
        off = _COMMAND_HEADER.size
        lengths, off = _unpack_floats(payload, off, m)
        tensions, off = _unpack_floats(payload, off, m)
        efforts, off = _unpack_floats(payload, off, p)
        return cls(utime, seq, lengths, tensions, efforts, hold=bool(flags & _HOLD))


@dataclass(eq=False)
class ArmStatus:
    """Arm status, arm → controller.

    Attributes:
        utime: arm clock [µs] (int64).
        seq: status sequence number (0 … 2⁶³−1), +1 per status.
        command_seq: ``seq`` of the last command applied, −1 if none yet.
        lengths: (m,) encoder cable lengths [m], m ≥ 1, finite.
        joint_positions: (p,) joint encoders [rad or m], p ≥ 0, finite.
        tensions: (m,) load-cell tensions [N], or None if the arm has no load cells. An element may be
            NaN (that load cell has no valid reading); inf is rejected.
        fault: bit field, 0 … 2³¹−1: ``FAULT_MOTOR`` = 1, ``FAULT_TENSION_LIMIT`` = 2,
            ``FAULT_EMERGENCY_STOP`` = 4 (other bits reserved, passed through).
    """

    utime: int
    seq: int
    command_seq: int
    lengths: np.ndarray
    joint_positions: np.ndarray
    tensions: np.ndarray | None
    fault: int = 0

    def __post_init__(self):
        self.utime = _check_int("utime", self.utime, _INT64_MIN, _INT64_MAX)
        self.seq = _check_int("seq", self.seq, 0, _INT64_MAX)
        self.command_seq = _check_int("command_seq", self.command_seq, -1, _INT64_MAX)
        self.lengths = _check_array("lengths", self.lengths)
        m = self.lengths.size
        if m < 1:
            raise ValueError("lengths: must have at least one cable")
        if m > _UINT16_MAX:
            raise ValueError(f"lengths: {m} cables, at most {_UINT16_MAX}")
        self.joint_positions = _check_array("joint_positions", self.joint_positions)
        if self.joint_positions.size > _UINT16_MAX:
            raise ValueError(f"joint_positions: {self.joint_positions.size} joints, at most {_UINT16_MAX}")
        if self.tensions is not None:
            self.tensions = _check_array("tensions", self.tensions, m, allow_nan=True)
        self.fault = _check_int("fault", self.fault, 0, _INT32_MAX)

    @classmethod
    def trusted(cls, utime, seq, command_seq, lengths, joint_positions, tensions, fault=0) -> ArmStatus:
        """A status from values its producer already guarantees (Python ints in range; 1-D float64
        arrays, lengths and tensions of one size m ≥ 1, finite but for NaN tensions), without the
        checks of the constructor: the arm emulator builds a thousand per second. A receiver still
        validates everything it decodes."""
        status = cls.__new__(cls)
        status.utime, status.seq, status.command_seq, status.fault = utime, seq, command_seq, fault
        status.lengths, status.joint_positions, status.tensions = lengths, joint_positions, tensions
        return status

    @property
    def num_cables(self) -> int:
        return self.lengths.size

    @property
    def num_joints(self) -> int:
        return self.joint_positions.size

    @property
    def has_tensions(self) -> bool:
        return self.tensions is not None

    def __eq__(self, other):
        if not isinstance(other, ArmStatus):
            return NotImplemented
        return (
            self.utime == other.utime
            and self.seq == other.seq
            and self.command_seq == other.command_seq
            and self.fault == other.fault
            and _f32_equal(self.lengths, other.lengths)
            and _f32_equal(self.joint_positions, other.joint_positions)
            and _f32_equal(self.tensions, other.tensions)
        )

    __hash__ = None  # mutable

    def encode(self) -> bytes:
        """The serial payload (framing version 1), little-endian."""
        header = _STATUS_HEADER.pack(
            self.utime,
            self.seq,
            self.command_seq,
            self.num_cables,
            self.num_joints,
            self.fault,
            _HAS_TENSIONS if self.has_tensions else 0,
        )
        parts = [self.lengths, self.joint_positions]
        if self.tensions is not None:
            parts.append(self.tensions)
        return header + np.concatenate(parts).astype("<f4").tobytes()

    @classmethod
    def decode(cls, payload: bytes) -> ArmStatus:
        """Parse a serial payload; raises ``ValueError`` if it is malformed."""
        payload = bytes(payload)
        if len(payload) < _STATUS_HEADER.size:
            raise ValueError(
                f"payload: {len(payload)} bytes, shorter than the {_STATUS_HEADER.size}-byte header"
            )
        utime, seq, command_seq, m, p, fault, flags = _STATUS_HEADER.unpack_from(payload)
        if flags & ~_HAS_TENSIONS:
            raise ValueError(f"flags: reserved bits set (0x{flags:08x})")
        has_tensions = bool(flags & _HAS_TENSIONS)
        expected = _STATUS_HEADER.size + 4 * (m + p + (m if has_tensions else 0))
        if len(payload) != expected:
            raise ValueError(f"payload: {len(payload)} bytes, expected {expected} for m={m}, p={p}")
        off = _STATUS_HEADER.size
        lengths, off = _unpack_floats(payload, off, m)
        joints, off = _unpack_floats(payload, off, p)
        tensions = _unpack_floats(payload, off, m)[0] if has_tensions else None
        return cls(utime, seq, command_seq, lengths, joints, tensions, fault=fault)


# --------------------------------------------------------------------------------------------- LCM


def _floats(values) -> list[float]:
    return [float(v) for v in values]


def command_to_lcm(cmd: CableCommand) -> cable_command_t:
    """:class:`CableCommand` → ``drake_cable_lcm.cable_command_t`` (float64, exact)."""
    msg = cable_command_t()
    msg.utime = cmd.utime
    msg.seq = cmd.seq
    msg.num_cables = cmd.num_cables
    msg.num_efforts = cmd.num_joints
    msg.lengths = _floats(cmd.lengths)
    msg.tensions = _floats(cmd.tensions)
    msg.efforts = _floats(cmd.efforts)
    msg.hold = cmd.hold
    return msg


def command_from_lcm(msg: cable_command_t) -> CableCommand:
    """``drake_cable_lcm.cable_command_t`` → :class:`CableCommand`; ``ValueError`` if invalid."""
    if msg.num_cables != len(msg.lengths) or msg.num_cables != len(msg.tensions):
        raise ValueError(f"num_cables: {msg.num_cables} does not match the array lengths")
    if msg.num_efforts != len(msg.efforts):
        raise ValueError(f"num_efforts: {msg.num_efforts} does not match len(efforts) = {len(msg.efforts)}")
    return CableCommand(
        utime=msg.utime,
        seq=msg.seq,
        lengths=np.asarray(msg.lengths, dtype=np.float64),
        tensions=np.asarray(msg.tensions, dtype=np.float64),
        efforts=np.asarray(msg.efforts, dtype=np.float64),
        hold=bool(msg.hold),
    )


def status_to_lcm(status: ArmStatus) -> arm_status_t:
    """:class:`ArmStatus` → ``drake_cable_lcm.arm_status_t`` (float64, exact)."""
    msg = arm_status_t()
    msg.utime = status.utime
    msg.seq = status.seq
    msg.command_seq = status.command_seq
    msg.num_cables = status.num_cables
    msg.num_joints = status.num_joints
    msg.lengths = _floats(status.lengths)
    msg.joint_positions = _floats(status.joint_positions)
    msg.has_tensions = status.has_tensions
    msg.num_tensions = status.num_cables if status.has_tensions else 0
    msg.tensions = _floats(status.tensions) if status.has_tensions else []
    msg.fault = status.fault
    return msg


def status_from_lcm(msg: arm_status_t) -> ArmStatus:
    """``drake_cable_lcm.arm_status_t`` → :class:`ArmStatus`; ``ValueError`` if invalid."""
    if msg.num_cables != len(msg.lengths):
        raise ValueError(f"num_cables: {msg.num_cables} does not match len(lengths) = {len(msg.lengths)}")
    if msg.num_joints != len(msg.joint_positions):
        raise ValueError(
            f"num_joints: {msg.num_joints} does not match len(joint_positions) = {len(msg.joint_positions)}"
        )
    expected_t = msg.num_cables if msg.has_tensions else 0
    if msg.num_tensions != expected_t or len(msg.tensions) != expected_t:
        raise ValueError(
            f"num_tensions: {msg.num_tensions} (len {len(msg.tensions)}), expected {expected_t} "
            f"with has_tensions={bool(msg.has_tensions)}"
        )
    tensions = np.asarray(msg.tensions, dtype=np.float64) if msg.has_tensions else None
    return ArmStatus(
        utime=msg.utime,
        seq=msg.seq,
        command_seq=msg.command_seq,
        lengths=np.asarray(msg.lengths, dtype=np.float64),
        joint_positions=np.asarray(msg.joint_positions, dtype=np.float64),
        tensions=tensions,
        fault=msg.fault,
    )
