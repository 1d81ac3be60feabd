"""Transports carrying :class:`CableCommand` / :class:`ArmStatus` between the controller and the arm.

One interface, :class:`Transport`, two implementations:

* :class:`LcmTransport`: through a ``pydrake.lcm.DrakeLcm``. With ``memq://`` (in-process) the two
  ends must share **one** ``DrakeLcm`` object: two ``DrakeLcm("memq://")`` instances are separate
  queues and never see each other's messages.
* :class:`SerialTransport`: version-1 framing (:mod:`drake_cable.hardware.serial_framing`) over a
  pyserial ``Serial`` or anything with ``read(n)``, ``write(data)`` and ``in_waiting`` (e.g.
  :class:`FdPort` around the master side of a pseudo-terminal from :func:`open_pty_pair`).

``role="controller"`` sends :class:`CableCommand` and receives :class:`ArmStatus`; ``role="arm"`` the
reverse. ``receive()`` never blocks and returns every valid message of the expected type that arrived
since the last call, oldest first; everything else is dropped and counted in ``rejected`` (keys
``"crc"``, ``"version"``, ``"type"``, ``"length"``, ``"payload"``) and ``frames_rejected``.
"""

from __future__ import annotations

import abc
import array
import collections
import errno
import fcntl
import os
import select
import termios
import time
import tty

from drake_cable.config.hardware import DEFAULT_BAUDRATE, DEFAULT_COMMAND_CHANNEL, DEFAULT_STATUS_CHANNEL
from drake_cable.hardware.lcmtypes.drake_cable_lcm import arm_status_t, cable_command_t
from drake_cable.hardware.messages import (
    ArmStatus,
    CableCommand,
    command_from_lcm,
    command_to_lcm,
    status_from_lcm,
    status_to_lcm,
)
from drake_cable.hardware.serial_framing import REJECT_REASONS, FrameDecoder, encode_frame

__all__ = [
    "DEFAULT_BAUDRATE",
    "DEFAULT_COMMAND_CHANNEL",
    "DEFAULT_STATUS_CHANNEL",
    "ROLES",
    "FdPort",
    "LcmTransport",
    "SerialTransport",
    "Transport",
    "open_pty_pair",
    "open_serial_transport",
]

ROLES = ("controller", "arm")


class Transport(abc.ABC):
    """A bidirectional, non-blocking message link seen from one end (``role``).

    Attributes:
        role: ``"controller"`` (sends :class:`CableCommand`, receives :class:`ArmStatus`) or ``"arm"``.
        send_type / receive_type: the message classes this end sends and accepts.
        rejected: counts of dropped frames/messages by reason.
    """

    def __init__(self, role: str):
        if role not in ROLES:
            raise ValueError(f"role: must be one of {ROLES}, got {role!r}")
        self.role = role
        self.send_type = CableCommand if role == "controller" else ArmStatus
        self.receive_type = ArmStatus if role == "controller" else CableCommand
        self._closed = False

    @property
    def closed(self) -> bool:
        return self._closed

    def _check_send(self, msg) -> None:
        if self._closed:
            raise RuntimeError(f"{type(self).__name__}: send() on a closed transport")
        if not isinstance(msg, self.send_type):
            raise TypeError(
                f"msg: the {self.role} side sends {self.send_type.__name__}, got {type(msg).__name__}"
            )

    @abc.abstractmethod
    def send(self, msg) -> None:
        """Send one message (:class:`CableCommand` on the controller side, :class:`ArmStatus` on the arm side)."""

    @abc.abstractmethod
    def receive(self) -> list:
        """All valid messages of ``receive_type`` that arrived since the last call (non-blocking)."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release the link; later ``receive()`` calls return ``[]``, ``send()`` raises."""

    @property
    @abc.abstractmethod
    def rejected(self) -> dict[str, int]:
        """Dropped frames/messages by reason (a fresh dict)."""

    @property
    def frames_rejected(self) -> int:
        """Corrupted or invalid frames/messages dropped so far."""
        return sum(self.rejected.values())

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# --------------------------------------------------------------------------------------------- LCM


class LcmTransport(Transport):
    """Messages over LCM (``pydrake.lcm.DrakeLcm``), as ``drake_cable_lcm`` types.

    Args:
        lcm: a ``DrakeLcm`` (or any ``DrakeLcmInterface``) to share, or a URL (non-empty, e.g.
            ``"memq://"``, ``"udpm://239.255.76.67:7667?ttl=0"``) for a new ``DrakeLcm`` owned by this
            transport. With ``memq://`` both ends must use the same ``DrakeLcm`` object.
        role: ``"controller"`` publishes commands on ``command_channel`` and subscribes to
            ``status_channel``; ``"arm"`` the reverse.
        max_pending: messages kept between two ``receive()`` calls; older ones beyond it are dropped
            (counted in ``messages_dropped``, not as rejected).

    ``receive()`` calls ``lcm.HandleSubscriptions(0)``. With a shared ``DrakeLcm`` that call may also
    dispatch messages for the other end; they are queued there until its own ``receive()``.
    Rejections: ``"type"`` for a message whose LCM fingerprint is not the expected type, ``"payload"``
    for one that does not decode or is invalid (wrong counts, NaN, …).
    """

    def __init__(
        self,
        lcm,
        role: str,
        command_channel: str = DEFAULT_COMMAND_CHANNEL,
        status_channel: str = DEFAULT_STATUS_CHANNEL,
        max_pending: int = 1000,
    ):
        super().__init__(role)
        if not command_channel or not status_channel:
            raise ValueError("command_channel/status_channel: must be non-empty")
        if command_channel == status_channel:
            raise ValueError(f"status_channel: must differ from command_channel ({command_channel!r})")
        if isinstance(lcm, str):
            if not lcm:
                raise ValueError("lcm: an explicit URL is required (an empty one means LCM's default)")
            from pydrake.lcm import DrakeLcm

            lcm = DrakeLcm(lcm)
            self._owns_lcm = True
        else:
            self._owns_lcm = False
        self.lcm = lcm
        self.command_channel = command_channel
        self.status_channel = status_channel
        if role == "controller":
            self.send_channel, self.receive_channel = command_channel, status_channel
            self._to_lcm, self._from_lcm, self._lcm_type = command_to_lcm, status_from_lcm, arm_status_t
        else:
            self.send_channel, self.receive_channel = status_channel, command_channel
            self._to_lcm, self._from_lcm, self._lcm_type = status_to_lcm, command_from_lcm, cable_command_t
        self._rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.messages_dropped = 0
        self._max_pending = int(max_pending)
        # The handler cannot be unsubscribed from a DrakeLcm in pydrake: it only touches this state.
        state = {"open": True, "pending": collections.deque()}
        self._state = state

        def _handler(data: bytes, state=state, limit=self._max_pending) -> None:
            if not state["open"]:
                return
            pending = state["pending"]
            if len(pending) >= limit:
                pending.popleft()
                state["dropped"] = state.get("dropped", 0) + 1
            pending.append(bytes(data))

        self.lcm.Subscribe(self.receive_channel, _handler)

    @property
    def url(self) -> str:
        return self.lcm.get_lcm_url()

    @property
    def rejected(self) -> dict[str, int]:
        return dict(self._rejected)

    def send(self, msg) -> None:
        self._check_send(msg)
        self.lcm.Publish(self.send_channel, self._to_lcm(msg).encode())

    def receive(self) -> list:
        if self._closed:
            return []
        self.lcm.HandleSubscriptions(0)
        pending = self._state["pending"]
        self.messages_dropped = self._state.get("dropped", 0)
        out = []
        fingerprint = self._lcm_type._get_packed_fingerprint()
        while pending:
            data = pending.popleft()
            if data[:8] != fingerprint:
                self._rejected["type"] += 1
                continue
            try:
                out.append(self._from_lcm(self._lcm_type.decode(data)))
            except Exception:  # noqa: BLE001 - truncated or invalid message
                self._rejected["payload"] += 1
        return out

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._state["open"] = False
        self._state["pending"].clear()
        if self._owns_lcm:
            self.lcm = None


# ------------------------------------------------------------------------------------------ serial


class SerialTransport(Transport):
    """Messages in version-1 frames over a byte stream.

    Args:
        port: a pyserial ``Serial`` opened with ``timeout=0`` (non-blocking reads), or anything with
            ``read(n) -> bytes`` (non-blocking), ``write(data)`` and ``in_waiting``; ``close()`` is
            called by :meth:`close` if ``owns_port``.
        role: ``"controller"`` or ``"arm"``.
        max_read: bytes read at most per ``receive()`` call (bounds the time spent there).

    ``rejected`` is the :class:`FrameDecoder`'s counts, with well-formed frames of the other direction's
    (or an unknown) type added under ``"type"``.
    """

    def __init__(self, port, role: str, owns_port: bool = True, max_read: int = 1 << 16):
        super().__init__(role)
        for attr in ("read", "write", "in_waiting"):
            if not hasattr(port, attr):
                raise TypeError(f"port: has no {attr!r} (need read/write/in_waiting)")
        self.port = port
        self.owns_port = owns_port
        self.max_read = int(max_read)
        self.decoder = FrameDecoder()
        self._wrong_type = 0

    @property
    def rejected(self) -> dict[str, int]:
        counts = dict(self.decoder.rejected)
        counts["type"] += self._wrong_type
        return counts

    def send(self, msg) -> None:
        self._check_send(msg)
        self.port.write(encode_frame(msg))

    def receive(self) -> list:
        if self._closed:
            return []
        budget = self.max_read
        out = []
        while budget > 0:
            n = min(int(self.port.in_waiting), budget)
            if n <= 0:
                break
            data = self.port.read(n)
            if not data:
                break
            budget -= len(data)
            for msg in self.decoder.feed(data):
                if isinstance(msg, self.receive_type):
                    out.append(msg)
                else:
                    self._wrong_type += 1
        return out

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self.owns_port and hasattr(self.port, "close"):
            self.port.close()


class FdPort:
    """A minimal non-blocking serial-port stand-in around a raw file descriptor (e.g. a pty master).

    ``read(n)`` returns what is available (``b""`` if nothing, or while the pty's other end is not
    open), ``in_waiting`` uses ``FIONREAD``, ``write(data)`` writes everything or raises
    ``TimeoutError`` after ``write_timeout`` seconds.
    """

    def __init__(self, fd: int, owns_fd: bool = True, write_timeout: float = 1.0):
        self.fd = fd
        self.owns_fd = owns_fd
        self.write_timeout = write_timeout
        flags = fcntl.fcntl(fd, fcntl.F_GETFL)
        fcntl.fcntl(fd, fcntl.F_SETFL, flags | os.O_NONBLOCK)

    @property
    def is_open(self) -> bool:
        return self.fd is not None

    @property
    def in_waiting(self) -> int:
        if self.fd is None:
            return 0
        buf = array.array("i", [0])
        try:
            fcntl.ioctl(self.fd, termios.FIONREAD, buf, True)
        except OSError:
            return 0
        return buf[0]

    def read(self, n: int = 1) -> bytes:
        if self.fd is None:
            raise OSError(errno.EBADF, "FdPort is closed")
        try:
            return os.read(self.fd, n)
        except BlockingIOError:
            return b""
        except OSError as exc:
            if exc.errno == errno.EIO:  # pty: the other end is not open (yet / any more)
                return b""
            raise

    def write(self, data: bytes) -> int:
        if self.fd is None:
            raise OSError(errno.EBADF, "FdPort is closed")
        view = memoryview(bytes(data))
        deadline = time.monotonic() + self.write_timeout
        while view:
            try:
                view = view[os.write(self.fd, view) :]
                continue
            except BlockingIOError:
                pass
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError(f"FdPort.write: {len(view)} bytes not written in {self.write_timeout} s")
            select.select([], [self.fd], [], remaining)
        return len(data)

    def close(self) -> None:
        if self.fd is not None and self.owns_fd:
            os.close(self.fd)
        self.fd = None


def open_serial_transport(
    port: str, role: str, baudrate: int = DEFAULT_BAUDRATE, write_timeout: float | None = 1.0
) -> SerialTransport:
    """Open ``port`` with pyserial (``timeout=0``) and wrap it in a :class:`SerialTransport`.

    ``write_timeout`` [s] bounds a blocked write (pyserial raises ``SerialTimeoutException``);
    ``None`` blocks until written.
    """
    import serial  # pyserial; imported here so the message layer works without it

    return SerialTransport(serial.Serial(port, baudrate, timeout=0, write_timeout=write_timeout), role)


def open_pty_pair() -> tuple[int, str]:
    """A pseudo-terminal: ``(master_fd, slave_device_path)``, both ends raw (``tty.setraw``).

    The slave's own descriptor is closed: open ``slave_device_path`` (e.g. with
    :func:`open_serial_transport`) for the other end, wrap ``master_fd`` in :class:`FdPort`. Bytes
    written to the master while no one has the slave open may be lost; the raw settings persist.
    The caller closes ``master_fd``.
    """
    master, slave = os.openpty()
    try:
        tty.setraw(master)
        tty.setraw(slave)
        path = os.ttyname(slave)
    except BaseException:
        os.close(master)
        raise
    finally:
        os.close(slave)
    return master, path
