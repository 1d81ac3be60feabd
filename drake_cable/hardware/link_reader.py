"""Reading a link as messages arrive: a thread that stamps each message's arrival time, and a
bounded wait for a given message (lock-step).

Both wait on the transport's file descriptor (serial), on its ``incoming`` event (in-process
links), or poll (other links), and never spin.
"""

from __future__ import annotations

import collections
import select
import threading
import time

__all__ = ["LinkReader", "transport_fileno", "wait_readable"]

_WAIT = 0.005  # [s] longest single wait on a file descriptor or event
_POLL_INTERVAL = 5e-4  # [s] poll interval of transports without either


def transport_fileno(transport) -> int | None:
    """A file descriptor to wait on for ``transport``'s incoming bytes, if it has one."""
    inner = getattr(transport, "inner", transport)
    port = getattr(inner, "port", None)
    if port is None:
        return None
    try:
        return int(port.fileno())
    except Exception:  # noqa: BLE001 - FdPort or a port without fileno()
        fd = getattr(port, "fd", None)
        return fd if isinstance(fd, int) else None


def wait_readable(transport, fd: int | None, timeout: float) -> None:
    """Sleep ≤ ``timeout`` [s] or until ``transport`` (descriptor ``fd``) may have input."""
    if fd is not None:
        try:
            select.select([fd], [], [], timeout)
        except (OSError, ValueError):
            time.sleep(timeout)
        return
    incoming = getattr(transport, "incoming", None)
    if incoming is not None:
        incoming.wait(timeout)
        incoming.clear()
    else:
        time.sleep(min(timeout, _POLL_INTERVAL))


class LinkReader:
    """A daemon thread that receives messages as they arrive and stamps their arrival time
    (``time.perf_counter()``); :meth:`drain` hands them over. A receive error ends the thread and
    is kept in :attr:`error`."""

    def __init__(self, transport):
        self.transport = transport
        self.inbox: collections.deque = collections.deque()
        self.error: str | None = None
        self.cpu_time = 0.0  # CPU time of the thread [s] (when it ended)
        self._stop = threading.Event()
        self._fd = transport_fileno(transport)
        self._incoming = getattr(transport, "incoming", None)
        self._thread = threading.Thread(target=self._run, name="drake-cable-link-reader", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        cpu0 = time.thread_time()
        try:
            self._loop()
        finally:
            self.cpu_time = time.thread_time() - cpu0

    def _loop(self) -> None:
        while not self._stop.is_set():
            if self._incoming is not None:
                self._incoming.clear()
            try:
                messages = self.transport.receive()
            except Exception as exc:  # noqa: BLE001 - the link went away: record it, stop reading
                self.error = f"{type(exc).__name__}: {exc}"
                return
            if messages:
                now = time.perf_counter()
                for msg in messages:
                    self.inbox.append((now, msg))
                continue
            if self._fd is not None:
                try:
                    select.select([self._fd], [], [], _WAIT)
                except (OSError, ValueError) as exc:
                    self.error = f"{type(exc).__name__}: {exc}"
                    return
            elif self._incoming is not None:
                self._incoming.wait(_WAIT)
            else:
                self._stop.wait(_POLL_INTERVAL)

    def drain(self) -> list:
        """Every (arrival time, message) received since the last call, oldest first."""
        out = []
        inbox = self.inbox
        while inbox:
            out.append(inbox.popleft())
        return out

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def stop(self, timeout: float = 1.0) -> None:
        self._stop.set()
        self._thread.join(timeout)
