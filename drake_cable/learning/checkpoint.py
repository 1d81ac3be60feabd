"""The ILC's checkpoint: everything a killed run needs to resume (the optimiser's state, the
normalisers, every rollout record, the iterations so far), as a typed dataclass written as JSON.

``checkpoint.json`` and ``history.csv`` (one row per rollout, for people and spreadsheets) are
written together after every iteration; both go through a temporary file and an atomic rename,
checkpoint last, and the checkpoint carries the number of history rows, so a reader can tell
they agree. :func:`read_checkpoint` refuses a corrupted or foreign file with a message that
names the file, what is wrong and how to proceed.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_cable.errors import DrakeCableError
from drake_cable.learning.records import RolloutRecord

__all__ = ["CHECKPOINT_VERSION", "Checkpoint", "ILCError", "read_checkpoint", "write_atomic"]

CHECKPOINT_VERSION = 2


class ILCError(DrakeCableError):
    """An ILC run cannot start or resume (e.g. the output directory holds another run)."""


@dataclass
class Checkpoint:
    """The state of an ILC run (see the module docstring).

    Attributes:
        fingerprint: a hash of the scenario's settings (minus executor and workers): a resumed
            run must have the same.
        scenario: the scenario's name.
        phases: the phases (preliminary runs, ``main``); ``phase_index`` the current one.
        optimizer: the current phase's optimiser ``state_dict()`` (None before its first iteration).
        normalizer: the main phase's normaliser state; ``pre_minima`` the preliminary runs' minima.
        records: every rollout so far, scored.
        iterations: per iteration: phase, iteration, evaluations, best P and θ so far, the
            iteration's best P.
        wall_time_s: time spent so far [s].
        finished: the run is complete (its outputs are written).
    """

    fingerprint: str
    scenario: str
    phases: list[str]
    normalizer: dict
    phase_index: int = 0
    optimizer: dict | None = None
    pre_minima: dict = field(default_factory=dict)
    records: list[RolloutRecord] = field(default_factory=list)
    iterations: list[dict] = field(default_factory=list)
    wall_time_s: float = 0.0
    finished: bool = False
    version: int = CHECKPOINT_VERSION

    def to_json(self) -> str:
        data = {
            "version": self.version,
            "fingerprint": self.fingerprint,
            "scenario": self.scenario,
            "phases": self.phases,
            "phase_index": self.phase_index,
            "optimizer": self.optimizer,
            "normalizer": self.normalizer,
            "pre_minima": self.pre_minima,
            "records": [r.to_dict() for r in self.records],
            "history_rows": len(self.records),
            "iterations": self.iterations,
            "wall_time_s": self.wall_time_s,
            "finished": self.finished,
        }
        return json.dumps(data, indent=1, default=_json_default)


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through ``path.tmp`` and an atomic rename (the old file stays
    whole until the new one is); the temporary file is removed when the write fails."""
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_checkpoint(path: Path) -> Checkpoint:
    """Read and check ``path``; raises :class:`ILCError` naming the file and the fault."""
    hint = "remove the folder (or choose another --out) to start a new run"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ILCError(f"{path}: cannot read the checkpoint ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ILCError(f"{path}: not a checkpoint (not UTF-8 text); {hint}") from None
    except json.JSONDecodeError as exc:
        raise ILCError(
            f"{path}: not a checkpoint (broken JSON: {exc.msg} at line {exc.lineno}); {hint}"
        ) from None
    if not isinstance(data, dict):
        raise ILCError(
            f"{path}: not a checkpoint (expected a JSON object, got {type(data).__name__}); {hint}"
        )
    version = data.get("version")
    if version != CHECKPOINT_VERSION:
        raise ILCError(
            f"{path}: checkpoint version {version!r}, this drake-cable reads version {CHECKPOINT_VERSION}; {hint}"
        )
    try:
        phases = [str(p) for p in data["phases"]]
        phase_index = int(data["phase_index"])
        records = [RolloutRecord.from_dict(r) for r in data["records"]]
        checkpoint = Checkpoint(
            fingerprint=str(data["fingerprint"]),
            scenario=str(data["scenario"]),
            phases=phases,
            normalizer=dict(data["normalizer"]),
            phase_index=phase_index,
            optimizer=data["optimizer"] if data["optimizer"] is None else dict(data["optimizer"]),
            pre_minima={str(k): float(v) for k, v in dict(data["pre_minima"]).items()},
            records=records,
            iterations=[dict(it) for it in data["iterations"]],
            wall_time_s=float(data["wall_time_s"]),
            finished=bool(data["finished"]),
        )
        rows = int(data["history_rows"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        missing = f"missing field {exc}" if isinstance(exc, KeyError) else f"bad field ({exc})"
        raise ILCError(f"{path}: not a complete checkpoint ({missing}); {hint}") from None
    if (
        not 0 <= phase_index <= len(phases)
        or rows != len(records)
        or not math.isfinite(checkpoint.wall_time_s)
    ):
        raise ILCError(
            f"{path}: an inconsistent checkpoint (phase {phase_index} of {len(phases)}, {rows} rows for {len(records)} records); {hint}"
        )
    return checkpoint
