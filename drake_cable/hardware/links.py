"""The links to an arm: opening the one a :class:`~drake_cable.config.hardware.HardwareConfig`
describes (with errors that name the setting instead of tracebacks from pyserial or LCM), and both
ends of an in-process link (one shared ``memq://`` ``DrakeLcm``, or a pseudo-terminal) for an
emulated arm in the same process.
"""

from __future__ import annotations

import threading
from pathlib import Path

import serial
from pydrake.lcm import DrakeLcm

from drake_cable.errors import HardwareError
from drake_cable.hardware.transport import (
    FdPort,
    LcmTransport,
    SerialTransport,
    Transport,
    open_pty_pair,
    open_serial_transport,
)

__all__ = ["HardwareError", "LockedTransport", "memq_link", "open_transport", "pty_link"]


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


def open_transport(hw, role: str = "controller", *, lcm=None) -> Transport:
    """One end of the link ``hw`` (a :class:`~drake_cable.config.hardware.HardwareConfig`) describes.

    ``lcm``: a ``DrakeLcm`` to use instead of opening ``hw.lcm_url`` (LCM only). Raises
    :class:`HardwareError` naming the setting when the link cannot be opened.
    """
    if hw.transport == "lcm":
        url = hw.lcm.lcm_url
        if lcm is None and not url:
            raise HardwareError("hardware.lcm.lcm_url: empty (an empty URL would mean LCM's default network)")
        try:
            return LcmTransport(
                lcm if lcm is not None else url,
                role,
                command_channel=hw.command_channel,
                status_channel=hw.status_channel,
            )
        except (RuntimeError, ValueError) as exc:
            raise HardwareError(f"hardware.lcm.lcm_url: cannot open LCM {url!r}: {exc}") from None
    if hw.transport == "serial":
        path = hw.serial_port
        if not path:
            raise HardwareError(
                "hardware.serial_port: no serial device given (e.g. /dev/ttyUSB0, or --serial-port)"
            )
        if not Path(path).exists():
            raise HardwareError(f"hardware.serial_port: {path}: no such device")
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
