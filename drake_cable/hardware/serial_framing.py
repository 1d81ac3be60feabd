"""Serial framing, version 1, for :class:`CableCommand` and :class:`ArmStatus`.

Frame layout (all multi-byte integers little-endian)::

    offset  size  field
    0       2     start marker 0xA5 0x5A
    2       1     version (1)
    3       1     message type (1 = CableCommand, 2 = ArmStatus)
    4       2     payload length n (uint16, 0 … 4096)
    6       n     payload (``CableCommand.encode()`` / ``ArmStatus.encode()``)
    6+n     2     CRC-16/CCITT-FALSE over bytes 2 … 5+n (version … payload), uint16

CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0; CRC("123456789") = 0x29B1.

:class:`FrameDecoder` is a streaming parser: it resynchronises on the start marker after garbage, never
raises on bad input bytes, and counts every rejected frame by reason in ``rejected``.
"""

from __future__ import annotations

import binascii
import struct

from drake_cable.hardware.messages import MAX_PAYLOAD, ArmStatus, CableCommand

__all__ = [
    "FRAME_OVERHEAD",
    "FRAMING_VERSION",
    "MARKER",
    "MAX_PAYLOAD",
    "MSG_ARM_STATUS",
    "MSG_CABLE_COMMAND",
    "REJECT_REASONS",
    "FrameDecoder",
    "crc16_ccitt_false",
    "encode_frame",
    "message_type",
]

MARKER = b"\xa5\x5a"
FRAMING_VERSION = 1
MSG_CABLE_COMMAND = 1
MSG_ARM_STATUS = 2
_HEADER = struct.Struct("<2sBBH")  # marker, version, type, payload length
_CRC = struct.Struct("<H")
#: Bytes of a frame besides its payload (6-byte header + 2-byte CRC).
FRAME_OVERHEAD = _HEADER.size + _CRC.size
#: Keys of ``FrameDecoder.rejected``.
REJECT_REASONS = ("crc", "version", "type", "length", "payload")

_TYPES = {MSG_CABLE_COMMAND: CableCommand, MSG_ARM_STATUS: ArmStatus}


def crc16_ccitt_false(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, not reflected, xorout 0) of ``data``."""
    return binascii.crc_hqx(bytes(data), crc)


def message_type(msg) -> int:
    """The framing type byte of a message object."""
    if isinstance(msg, CableCommand):
        return MSG_CABLE_COMMAND
    if isinstance(msg, ArmStatus):
        return MSG_ARM_STATUS
    raise TypeError(f"msg: expected CableCommand or ArmStatus, got {type(msg).__name__}")


def encode_frame(msg: CableCommand | ArmStatus) -> bytes:
    """The complete version-1 frame carrying ``msg``.

    Raises ``TypeError`` for another object and ``ValueError`` if the payload exceeds 4096 bytes.
    """
    mtype = message_type(msg)
    payload = msg.encode()
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload: {len(payload)} bytes, more than the maximum {MAX_PAYLOAD}")
    body = _HEADER.pack(MARKER, FRAMING_VERSION, mtype, len(payload))[2:] + payload
    return MARKER + body + _CRC.pack(crc16_ccitt_false(body))


class FrameDecoder:
    """Streaming decoder of version-1 frames.

    ``feed(data)`` appends bytes and returns every message completed by them, in order. Bytes before a
    start marker are skipped (counted in ``bytes_skipped``). A frame is rejected, counted in
    ``rejected[reason]``, and parsing resumes after its start marker, when:

    * ``"version"``: the version byte is not 1 (nothing after it can be trusted);
    * ``"length"``: the payload length exceeds 4096;
    * ``"crc"``: the CRC does not match (the bytes after the marker are searched again, so a frame
      hidden behind a corrupted length field is not lost);
    * ``"type"``: the CRC is good but the type byte is unknown (the whole frame is skipped);
    * ``"payload"``: the CRC is good but the payload does not decode into a valid message (whole frame
      skipped).
    """

    def __init__(self):
        self._buf = bytearray()
        self.rejected: dict[str, int] = dict.fromkeys(REJECT_REASONS, 0)
        self.frames_decoded = 0
        self.bytes_skipped = 0

    @property
    def frames_rejected(self) -> int:
        """Total number of rejected frames, all reasons."""
        return sum(self.rejected.values())

    @property
    def buffered(self) -> int:
        """Bytes held while waiting for the rest of a frame."""
        return len(self._buf)

    def reset(self) -> None:
        """Drop buffered bytes (the counters are kept)."""
        self._buf.clear()

    def _skip(self, n: int) -> None:
        del self._buf[:n]

    def feed(self, data: bytes) -> list[CableCommand | ArmStatus]:
        """Append ``data`` and return the messages it completes. Never raises on bad bytes."""
        if data:
            self._buf += data
        out: list[CableCommand | ArmStatus] = []
        buf = self._buf
        while True:
            start = buf.find(MARKER)
            if start < 0:
                # Keep a trailing first marker byte: the second one may come with the next feed.
                keep = 1 if buf[-1:] == MARKER[:1] else 0
                self.bytes_skipped += len(buf) - keep
                del buf[: len(buf) - keep]
                return out
            if start:
                self.bytes_skipped += start
                self._skip(start)
            if len(buf) < _HEADER.size:
                return out
            _, version, mtype, length = _HEADER.unpack_from(buf)
            if version != FRAMING_VERSION:
                self.rejected["version"] += 1
                self._skip(len(MARKER))
                continue
            if length > MAX_PAYLOAD:
                self.rejected["length"] += 1
                self._skip(len(MARKER))
                continue
            end = _HEADER.size + length + _CRC.size
            if len(buf) < end:
                return out
            body = bytes(buf[len(MARKER) : _HEADER.size + length])
            (crc,) = _CRC.unpack_from(buf, _HEADER.size + length)
            if crc != crc16_ccitt_false(body):
                self.rejected["crc"] += 1
                self._skip(len(MARKER))
                continue
            cls = _TYPES.get(mtype)
            if cls is None:
                self.rejected["type"] += 1
                self._skip(end)
                continue
            try:
                msg = cls.decode(body[_HEADER.size - len(MARKER) :])
            except Exception:  # noqa: BLE001 - bad bytes never raise
                self.rejected["payload"] += 1
                self._skip(end)
                continue
            self._skip(end)
            self.frames_decoded += 1
            out.append(msg)
