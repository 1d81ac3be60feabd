"""JSON output for summaries and reports: numpy values become Python numbers and non-finite
floats become ``null``, so every file is strict JSON that any tool can read."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np


def json_safe(value):
    """A copy of ``value`` with numpy scalars/arrays converted and NaN/±inf replaced by None."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if value is None or isinstance(value, (bool, int, str)):
        return value
    return str(value)


def write_json(path: str | Path, data) -> None:
    """Write strict JSON (see :func:`json_safe`)."""
    Path(path).write_text(json.dumps(json_safe(data), indent=2, allow_nan=False))
