"""The status side of :class:`~drake_cable.emulator.arm.ArmEmulator`: sampling the arm, the
status message or serial frame, and the fault injection (dropped, delayed, corrupted statuses,
an arm that stops answering).

:class:`ArmStatuses` is a part of ``ArmEmulator`` (its base class), split off to keep each file
about one thing; it uses the emulator's physics, config, link and statistics.
"""

from __future__ import annotations

import numpy as np

from drake_cable.emulator.status_frame import encode_status_frame
from drake_cable.hardware.messages import FAULT_TENSION_LIMIT, ArmStatus, status_to_lcm

__all__ = ["ArmStatuses"]


class ArmStatuses:
    """Statuses and fault injection of the emulated arm (see the module docstring)."""

    @staticmethod
    def _quantise(values: np.ndarray, step: float) -> np.ndarray:
        return values if step <= 0 else np.round(values / step) * step

    def _sample_for_status(self):
        """The current sample, counted in the statistics and the true history."""
        future = self._future
        sample = future[self._k_now][1] if future and self._k_now in future else self.physics.sample()
        stats = self.stats
        stats.max_stretch = max(stats.max_stretch, float(np.abs(sample.stretch).max()))
        stats.max_tension = max(stats.max_tension, float(sample.tensions.max()))
        with self._lock:
            self.history.append((sample.t, sample.q, sample.winch_lengths))
        return sample

    def _status_of(self, sample, seq: int) -> ArmStatus:
        cfg = self.config
        return ArmStatus.trusted(  # the arm's own numbers: finite, of the right sizes
            utime=int(round(sample.t * 1e6)),
            seq=seq,
            command_seq=self._last_command_seq,
            lengths=self._quantise(sample.winch_lengths, cfg.length_resolution),
            joint_positions=self._quantise(sample.q[self._actuated], cfg.joint_resolution),
            tensions=sample.tensions if cfg.load_cells else None,
            fault=FAULT_TENSION_LIMIT if sample.tensions.max() >= cfg.tension_limit else 0,
        )

    def _frame_of(self, sample, seq: int) -> bytes:
        """The serial frame of a status (the compiled fast path, same bytes as ``encode_frame``)."""
        cfg = self.config
        n = encode_status_frame(
            self._frame,
            utime=int(round(sample.t * 1e6)),
            seq=seq,
            command_seq=self._last_command_seq,
            lengths=sample.winch_lengths,
            length_resolution=cfg.length_resolution,
            joint_positions=sample.q[self._actuated],
            joint_resolution=cfg.joint_resolution,
            tensions=sample.tensions if cfg.load_cells else None,
            fault=FAULT_TENSION_LIMIT if sample.tensions.max() >= cfg.tension_limit else 0,
        )
        return self._frame[:n].tobytes()

    def _new_status(self):
        """The next status of the current state: frame bytes on a serial link, else an
        :class:`ArmStatus`; its seq is taken."""
        sample = self._sample_for_status()
        seq = self._status_seq
        self._status_seq += 1
        return self._frame_of(sample, seq) if self._port is not None else self._status_of(sample, seq)

    def make_status(self) -> ArmStatus:
        """The status of the current state (without sending it); takes the next seq."""
        sample = self._sample_for_status()
        seq = self._status_seq
        self._status_seq += 1
        return self._status_of(sample, seq)

    def _corrupted_send(self, status) -> None:
        """Send a status damaged: serial frames get one payload byte flipped (the CRC fails), LCM
        messages are truncated (they do not decode)."""
        transport = self.transport
        inner = getattr(transport, "inner", transport)
        lock = getattr(transport, "lock", None)
        if self._port is not None:
            frame = bytearray(status)
            i = int(self._rng.integers(6, len(frame) - 2))
            frame[i] ^= 0xFF
            self._port.write(bytes(frame))
        else:
            data = status_to_lcm(status).encode()
            cut = int(self._rng.integers(9, len(data)))
            if lock is not None:
                with lock:
                    inner.lcm.Publish(inner.send_channel, data[:cut])
            else:
                inner.lcm.Publish(inner.send_channel, data[:cut])

    def _emit(self, kind: str, status) -> bool:
        """Send a status (frame bytes or :class:`ArmStatus`, see :meth:`_next_status`)."""
        try:
            if kind == "corrupt":
                self._corrupted_send(status)
                self.stats.statuses_corrupted += 1
            elif self._port is not None:
                self._port.write(status)
                self.stats.statuses_sent += 1
            else:
                self.transport.send(status)
                self.stats.statuses_sent += 1
            return True
        except (TimeoutError, BlockingIOError):
            self.stats.statuses_unsent += 1
        except Exception as exc:  # noqa: BLE001 - the controller side went away: keep emulating
            self.stats.statuses_unsent += 1
            self.stats.link_error = f"send: {type(exc).__name__}: {exc}"
        return False

    def _answering(self, now: float) -> bool:
        cfg = self.config
        if (
            cfg.stop_after > 0
            and self._first_command_time is not None
            and now >= self._first_command_time + cfg.stop_after
        ):
            self._stopped_answering = True
        return not self._stopped_answering

    def _status_tick(self, now: float) -> None:
        """One regular status, with the fault injection."""
        cfg = self.config
        status = self._new_status()
        if not self._answering(now):
            self.stats.statuses_dropped += 1
            return
        if cfg.drop_probability > 0 and self._rng.random() < cfg.drop_probability:
            self.stats.statuses_dropped += 1
            return
        kind = (
            "corrupt"
            if cfg.corrupt_probability > 0 and self._rng.random() < cfg.corrupt_probability
            else "ok"
        )
        if cfg.added_delay > 0:
            self._delayed.append((now + cfg.added_delay, kind, status))
        else:
            self._emit(kind, status)

    def _flush_delayed(self, now: float) -> None:
        while self._delayed and self._delayed[0][0] <= now:
            _, kind, status = self._delayed.popleft()
            self._emit(kind, status)
