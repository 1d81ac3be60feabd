"""The lock-step clock between a controller and an emulated arm.

In lock-step the arm's time moves only when the controller's loop asks: before each receive
event at time t the controller calls ``clock.advance(t, command_seq)`` (``command_seq``: the last
command it sent), the arm applies the commands up to that one, simulates to t, sends its statuses
over the normal link (serial frames or LCM) and answers with the ``seq`` of the status it sent at
t; the controller then reads the link until that status is in. Nothing depends on how fast either
side runs, so a lock-step run gives the same trace on any machine, loaded or not.

The clock is a side channel next to the wire protocol (which is unchanged):

* :class:`DirectArmClock`: the arm in this process (a plain call).
* :class:`ConnectionArmClock`: the arm in another process, over a
  ``multiprocessing.connection`` pipe or Unix socket (:func:`clock_listener`, :func:`clock_client`);
  the arm side answers with :func:`serve_clock`. Requests are ``("advance", t, command_seq)``,
  answers ``("status", seq)`` with seq None when the arm does not answer (stopped, lost).
"""

from __future__ import annotations

import os
import select
import tempfile
from multiprocessing.connection import Client, Listener
from pathlib import Path

__all__ = [
    "ConnectionArmClock",
    "DirectArmClock",
    "clock_client",
    "clock_listener",
    "serve_clock",
]

#: [s] the longest a controller waits for the arm's answer before it counts the arm as lost.
ANSWER_TIMEOUT = 60.0


class DirectArmClock:
    """The lock-step clock of an :class:`~drake_cable.emulator.arm.ArmEmulator` in this process."""

    def __init__(self, emulator):
        self.emulator = emulator
        self.error: str | None = None

    def advance(self, t: float, command_seq: int) -> int | None:
        """Advance the arm to ``t`` [s] after command ``command_seq``; the seq of its status at t
        (None: the arm did not answer)."""
        return self.emulator.lockstep_advance(t, command_seq)

    def close(self) -> None:
        pass


class ConnectionArmClock:
    """The lock-step clock of an arm in another process, over a ``multiprocessing`` connection."""

    def __init__(self, connection, timeout: float = ANSWER_TIMEOUT):
        self.connection = connection
        self.timeout = timeout
        self.error: str | None = None

    def advance(self, t: float, command_seq: int) -> int | None:
        if self.error:
            return None
        try:
            self.connection.send(("advance", float(t), int(command_seq)))
            if not self.connection.poll(self.timeout):
                self.error = f"lock-step: the arm did not answer within {self.timeout:g} s"
                return None
            kind, seq = self.connection.recv()
        except (EOFError, OSError, BrokenPipeError) as exc:
            self.error = f"lock-step: the arm's clock connection closed ({type(exc).__name__})"
            return None
        return seq if kind == "status" else None

    def close(self) -> None:
        try:
            self.connection.close()
        except OSError:
            pass


def serve_clock(emulator, connection, stop_fds: tuple = ()) -> None:
    """The arm side: answer ``connection``'s advance requests with
    :meth:`~drake_cable.emulator.arm.ArmEmulator.lockstep_advance` until the connection closes,
    the emulator is stopped, or one of ``stop_fds`` becomes readable."""
    fd = connection.fileno()
    while not emulator.stopped:
        try:
            readable, _, _ = select.select([fd, *stop_fds], [], [], 0.1)
        except (OSError, ValueError):
            return
        if any(s in readable for s in stop_fds):
            return
        if fd not in readable:
            continue
        try:
            request = connection.recv()
        except (EOFError, OSError):
            return
        if not (isinstance(request, tuple) and len(request) == 3 and request[0] == "advance"):
            continue
        _, t, command_seq = request
        seq = emulator.lockstep_advance(float(t), int(command_seq))
        try:
            connection.send(("status", seq))
        except (OSError, BrokenPipeError):
            return


def clock_listener() -> tuple[Listener, str]:
    """A Unix-socket listener for one controller's lock-step clock, in a fresh private folder;
    returns (listener, socket path)."""
    folder = tempfile.mkdtemp(prefix="drake-cable-clock-")
    os.chmod(folder, 0o700)
    path = str(Path(folder) / "clock.sock")
    return Listener(path, family="AF_UNIX"), path


def clock_client(path: str, timeout: float = ANSWER_TIMEOUT) -> ConnectionArmClock:
    """Connect to an arm's lock-step clock socket (``drake-cable emulate --lockstep`` prints it)."""
    if not Path(path).exists():
        raise FileNotFoundError(f"{path}: no such lock-step clock socket")
    return ConnectionArmClock(Client(path, family="AF_UNIX"), timeout)
