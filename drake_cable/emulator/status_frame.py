"""The emulated arm's status frames, encoded in one compiled call.

The arm sends a thousand statuses a second; building an :class:`~drake_cable.hardware.messages.ArmStatus`
and encoding it in Python costs more than the arm's physics. :func:`encode_status_frame` writes the
same bytes as ``encode_frame(ArmStatus(...))`` (serial framing version 1, see
``docs/hardware_protocol.md``; tested byte for byte) straight from the arm's arrays, with the
encoder quantisation applied, into a reusable buffer.
"""

from __future__ import annotations

import sys

import numpy as np
from numba import njit

from drake_cable.hardware.serial_framing import FRAMING_VERSION, MSG_ARM_STATUS

__all__ = ["encode_status_frame", "status_frame_size"]

if sys.byteorder != "little":  # pragma: no cover - every platform Drake ships for is little-endian
    raise ImportError("drake_cable.emulator.status_frame assumes a little-endian machine")


def _crc_table() -> np.ndarray:
    table = np.zeros(256, dtype=np.uint16)
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
        table[byte] = crc & 0xFFFF
    return table


_CRC_TABLE = _crc_table()
_HEADER = 6  # marker (2), version, type, payload length (2)
_STATUS_FIXED = 36  # utime, seq, command_seq (3 × 8), m, p (2 × 2), fault, flags (2 × 4)


def status_frame_size(m: int, p: int, has_tensions: bool) -> int:
    """Bytes of a status frame with m cables and p joints."""
    return _HEADER + _STATUS_FIXED + 4 * (m + p + (m if has_tensions else 0)) + 2


@njit(cache=True)
def _put_int(buf, offset, value, size):
    for i in range(size):
        buf[offset + i] = (value >> (8 * i)) & 0xFF


@njit(cache=True)
def _put_floats(buf, offset, values, step):
    scratch = np.empty(values.shape[0], dtype=np.float32)
    for i in range(values.shape[0]):
        x = values[i]
        scratch[i] = np.round(x / step) * step if step > 0.0 else x
    raw = scratch.view(np.uint8)
    for i in range(raw.shape[0]):
        buf[offset + i] = raw[i]
    return offset + raw.shape[0]


@njit(cache=True)
def _encode(buf, table, version, mtype, utime, seq, command_seq, lengths, length_step, joints, joint_step,
            tensions, has_tensions, fault):  # fmt: skip
    m = lengths.shape[0]
    p = joints.shape[0]
    payload = 36 + 4 * (m + p + (m if has_tensions else 0))
    buf[0] = 0xA5
    buf[1] = 0x5A
    buf[2] = version
    buf[3] = mtype
    _put_int(buf, 4, payload, 2)
    o = 6
    _put_int(buf, o, utime, 8)
    _put_int(buf, o + 8, seq, 8)
    _put_int(buf, o + 16, command_seq, 8)
    _put_int(buf, o + 24, m, 2)
    _put_int(buf, o + 26, p, 2)
    _put_int(buf, o + 28, fault, 4)
    _put_int(buf, o + 32, 1 if has_tensions else 0, 4)
    o = _put_floats(buf, o + 36, lengths, length_step)
    o = _put_floats(buf, o, joints, joint_step)
    if has_tensions:
        o = _put_floats(buf, o, tensions, 0.0)
    crc = 0xFFFF
    for i in range(2, o):  # CRC-16/CCITT-FALSE over version … payload
        crc = ((crc << 8) & 0xFFFF) ^ table[((crc >> 8) ^ buf[i]) & 0xFF]
    buf[o] = crc & 0xFF
    buf[o + 1] = crc >> 8
    return o + 2


def encode_status_frame(
    buffer: np.ndarray,
    *,
    utime: int,
    seq: int,
    command_seq: int,
    lengths: np.ndarray,
    length_resolution: float,
    joint_positions: np.ndarray,
    joint_resolution: float,
    tensions: np.ndarray | None,
    fault: int,
) -> int:
    """Write one status frame into ``buffer`` (uint8, at least :func:`status_frame_size` bytes);
    returns its length. ``lengths`` and ``joint_positions`` are rounded to their resolutions
    (0: not rounded) before the float32 conversion, as the arm's encoders are."""
    return _encode(
        buffer,
        _CRC_TABLE,
        FRAMING_VERSION,
        MSG_ARM_STATUS,
        utime,
        seq,
        command_seq,
        lengths,
        float(length_resolution),
        joint_positions,
        float(joint_resolution),
        tensions if tensions is not None else lengths,
        tensions is not None,
        fault,
    )
