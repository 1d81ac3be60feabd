"""The ILC's checkpoint: everything a killed run needs to resume (the optimiser's state, the
normalisers, every rollout record, the iterations so far), as a typed dataclass written as JSON.

``checkpoint.json`` and ``history.csv`` (one row per rollout, for people and spreadsheets) are
written together after every iteration as one output set (:mod:`drake_cable.output_set`: both
or neither replace the previous pair), and the checkpoint carries the number of history rows.
:func:`read_checkpoint` refuses a corrupted or foreign file — not a regular file, over
:data:`MAX_CHECKPOINT_BYTES`, not UTF-8, not JSON, a duplicate key, nested deeper than a
checkpoint is, a missing, unknown or mistyped field, an optimiser state that does not rebuild,
numbers that disagree — with a message that names the file, what is wrong and (``hint``) how to
proceed; the file itself is never changed.
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_cable.errors import DrakeCableError
from drake_cable.learning.optimizers import optimizer_from_state
from drake_cable.learning.records import RolloutRecord

__all__ = ["CHECKPOINT_VERSION", "MAX_CHECKPOINT_BYTES", "Checkpoint", "ILCError", "read_checkpoint"]

CHECKPOINT_VERSION = 2
#: A checkpoint holds ~0.5 kB per rollout: 256 MiB is half a million rollouts.
MAX_CHECKPOINT_BYTES = 256 * 2**20
#: Deeper than any checkpoint (the optimiser's history entries are 4 levels down).
_MAX_DEPTH = 12
_PHASES = ("pre_E", "pre_C", "pre_D", "main")
_NORMALIZATIONS = ("baseline", "running_min", "separate")
#: How to proceed after a refused checkpoint.
RESTART_HINT = "the file is left as it is; move the folder away (or choose another --out) to start a new run"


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


# ---------------------------------------------------------------------------------- reading


class _Bad(Exception):
    """A checkpoint field is wrong (message: ``field: what``)."""


def _no_duplicates(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise _Bad(f"the key {key!r} appears twice in one object")
        out[key] = value
    return out


def _depth(value) -> int:
    """Nesting depth of parsed JSON, without recursion."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > _MAX_DEPTH:
            break
        if isinstance(item, dict):
            stack.extend((v, depth + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, depth + 1) for v in item)
    return deepest


def _name(value) -> str:
    return (
        "null"
        if value is None
        else {dict: "an object", list: "a list", str: "text", bool: "a boolean"}.get(
            type(value), type(value).__name__
        )
    )


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


_KINDS = {
    "int": (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    "number": (_is_number, "a number"),
    "finite": (lambda v: _is_number(v) and math.isfinite(v), "a finite number"),
    "str": (lambda v: isinstance(v, str), "text"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "list": (lambda v: isinstance(v, list), "a list"),
    "dict": (lambda v: isinstance(v, dict), "an object"),
}


def _get(data: dict, key: str, kind: str, where: str = ""):
    """``data[key]`` checked to be of ``kind`` (a key of ``_KINDS``, optionally ``|null``)."""
    if key not in data:
        raise _Bad(f"{where}{key}: missing")
    value = data[key]
    kind, _, null = kind.partition("|")
    if null and value is None:
        return None
    test, expected = _KINDS[kind]
    if not test(value):
        raise _Bad(f"{where}{key}: expected {expected}{' or null' if null else ''}, got {_name(value)}")
    return value


def _numbers(values, where: str) -> list[float]:
    if not isinstance(values, list) or not all(_is_number(v) for v in values):
        raise _Bad(f"{where}: expected a list of numbers")
    return [float(v) for v in values]


def _number_map(values, where: str) -> dict[str, float]:
    if not isinstance(values, dict) or not all(_is_number(v) for v in values.values()):
        raise _Bad(f"{where}: expected an object of numbers")
    return {k: float(v) for k, v in values.items()}


_RECORD_FIELDS = {
    "theta": "list",
    "success": "bool",
    "failure_reason": "str|null",
    "failure_time": "number|null",
    "parts": "dict",
    "wall_time_s": "number",
    "summary": "dict",
    "phase": "str",
    "iteration": "int",
    "index": "int",
    "P": "number",
}
_ITERATION_FIELDS = {
    "phase": "str",
    "iteration": "int",
    "evaluations": "int",
    "best_P": "number|null",
    "best_theta": "list|null",
    "iteration_best_P": "number|null",
}
_TOP_FIELDS = {
    "version", "fingerprint", "scenario", "phases", "phase_index", "optimizer", "normalizer",
    "pre_minima", "records", "history_rows", "iterations", "wall_time_s", "finished",
}  # fmt: skip


def _record(data, i: int, phases: list[str], width: int | None) -> RolloutRecord:
    where = f"records[{i}]."
    if not isinstance(data, dict):
        raise _Bad(f"records[{i}]: expected an object, got {_name(data)}")
    for key, kind in _RECORD_FIELDS.items():
        _get(data, key, kind, where)
    theta = _numbers(data["theta"], f"{where}theta")
    if width is not None and len(theta) != width:
        raise _Bad(f"{where}theta: {len(theta)} values, records[0] has {width}")
    if data["phase"] not in (*phases, "theta0"):
        raise _Bad(f"{where}phase: {data['phase']!r} is not a phase of this run ({', '.join(phases)})")
    _number_map(data["parts"], f"{where}parts")
    return RolloutRecord.from_dict(data)


def _parse(data) -> Checkpoint:
    if not isinstance(data, dict):
        raise _Bad(f"expected a JSON object, got {_name(data)}")
    version = data.get("version")
    if "version" not in data:
        raise _Bad("version: missing (not an ILC checkpoint)")
    if version != CHECKPOINT_VERSION:
        raise _Bad(f"version: {version!r}, this drake-cable reads version {CHECKPOINT_VERSION}")
    unknown = sorted(set(data) - _TOP_FIELDS)
    if unknown:
        raise _Bad(f"{unknown[0]}: not a checkpoint field")
    fingerprint = _get(data, "fingerprint", "str")
    scenario = _get(data, "scenario", "str")
    phases = _get(data, "phases", "list")
    if not phases or not all(p in _PHASES for p in phases) or phases[-1] != "main":
        raise _Bad(f"phases: expected preliminary phases and 'main' last, got {phases!r}"[:200])
    phase_index = _get(data, "phase_index", "int")
    if not 0 <= phase_index <= len(phases):
        raise _Bad(f"phase_index: {phase_index} for {len(phases)} phase(s)")
    optimizer = _get(data, "optimizer", "dict|null")
    if optimizer is not None:
        try:
            optimizer_from_state(optimizer)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
            raise _Bad(f"optimizer: not an optimiser state ({str(exc)[:160]})") from None
    normalizer = _get(data, "normalizer", "dict")
    mode = _get(normalizer, "mode", "str", "normalizer.")
    if mode not in _NORMALIZATIONS:
        raise _Bad(f"normalizer.mode: {mode!r} is not one of {', '.join(_NORMALIZATIONS)}")
    parts = _get(normalizer, "parts", "list", "normalizer.")
    if not parts or not all(p in ("E", "C", "D") for p in parts):
        raise _Bad(f"normalizer.parts: expected some of E, C, D, got {parts!r}"[:200])
    _number_map(_get(normalizer, "values", "dict", "normalizer."), "normalizer.values")
    pre_minima = _number_map(_get(data, "pre_minima", "dict"), "pre_minima")
    records_data = _get(data, "records", "list")
    width = None
    records = []
    for i, item in enumerate(records_data):
        records.append(_record(item, i, phases, width))
        width = len(records[0].theta)
    rows = _get(data, "history_rows", "int")
    if rows != len(records):
        raise _Bad(f"history_rows: {rows} for {len(records)} records (the checkpoint disagrees with itself)")
    iterations = _get(data, "iterations", "list")
    for i, it in enumerate(iterations):
        if not isinstance(it, dict):
            raise _Bad(f"iterations[{i}]: expected an object, got {_name(it)}")
        for key, kind in _ITERATION_FIELDS.items():
            _get(it, key, kind, f"iterations[{i}].")
        if it["phase"] not in phases:
            raise _Bad(f"iterations[{i}].phase: {it['phase']!r} is not a phase of this run")
    wall = _get(data, "wall_time_s", "finite")
    if wall < 0:
        raise _Bad(f"wall_time_s: negative ({wall})")
    finished = _get(data, "finished", "bool")
    if finished and phase_index != len(phases):
        raise _Bad(f"finished: true, but the run is in phase {phase_index} of {len(phases)}")
    return Checkpoint(
        fingerprint=fingerprint,
        scenario=scenario,
        phases=list(phases),
        normalizer=dict(normalizer),
        phase_index=phase_index,
        optimizer=optimizer,
        pre_minima=pre_minima,
        records=records,
        iterations=[dict(it) for it in iterations],
        wall_time_s=float(wall),
        finished=finished,
    )


def read_checkpoint(path: Path) -> Checkpoint:
    """Read and check ``path``; raises :class:`ILCError` naming the file, the fault and (hint)
    how to proceed. The file is only read."""
    path = Path(path)

    def refuse(what: str) -> ILCError:
        return ILCError(f"{path}: {what}", hint=RESTART_HINT)

    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise refuse("not a checkpoint (not a regular file)")
        if info.st_size > MAX_CHECKPOINT_BYTES:
            raise refuse(
                f"not a checkpoint ({info.st_size / 2**20:.0f} MiB, more than any checkpoint: "
                f"{MAX_CHECKPOINT_BYTES // 2**20} MiB)"
            )
        raw = path.read_bytes()
    except OSError as exc:
        raise ILCError(f"{path}: cannot read the checkpoint ({exc.strerror})") from None
    if not raw.strip():
        raise refuse("an empty checkpoint (the run was interrupted by an older drake-cable?)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise refuse(f"not a checkpoint (not UTF-8 text: byte {exc.start})") from None
    try:
        data = json.loads(text, object_pairs_hook=_no_duplicates)
    except json.JSONDecodeError as exc:
        raise refuse(
            f"not a checkpoint (broken JSON: {exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    except RecursionError:
        raise refuse(f"not a checkpoint (nested deeper than {_MAX_DEPTH} levels)") from None
    except _Bad as exc:
        raise refuse(f"not a checkpoint ({exc})") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise refuse(f"not a checkpoint ({str(exc)[:160]})") from None
    if _depth(data) > _MAX_DEPTH:
        raise refuse(f"not a checkpoint (nested deeper than {_MAX_DEPTH} levels)")
    try:
        return _parse(data)
    except _Bad as exc:
        raise refuse(f"not a valid checkpoint: {exc}") from None
    except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as exc:
        raise refuse(f"not a valid checkpoint ({type(exc).__name__}: {str(exc)[:160]})") from None
