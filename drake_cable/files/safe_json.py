"""Reading untrusted JSON (a checkpoint, a summary a user hands back): the limits of
:mod:`drake_cable.files.safe_yaml` for JSON text.

:func:`load_json` refuses text over :data:`MAX_BYTES`, non-UTF-8 files (:func:`read_json`),
duplicate keys, ``NaN``/``Infinity`` literals, numbers beyond a double or 64-bit integers,
nesting deeper than :data:`~drake_cable.files.safe_yaml.MAX_DEPTH`, and text that is not
JSON, each as one error ``SOURCE: FIELD: what is wrong``. (JSON has no aliases: its size
bounds its expansion.)
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from drake_cable.errors import InputError
from drake_cable.files.safe_yaml import MAX_DEPTH
from drake_cable.files.text import ErrorFactory, describe, read_text

__all__ = ["MAX_BYTES", "load_json", "read_json"]

#: Largest JSON text [bytes].
MAX_BYTES = 64 << 20
_INT64 = 2**63 - 1


class _Refused(Exception):
    pass


def _pairs(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise _Refused(f"duplicate key {describe(key)}")
        out[key] = value
    return out


def _constant(name):
    raise _Refused(f"{name} is not a JSON number")


def _integer(text: str) -> int:
    if len(text.lstrip("-")) > 19 or abs(int(text)) > _INT64:
        raise _Refused(f"the integer {describe(text)} is beyond 64 bits")
    return int(text)


def _float(text: str) -> float:
    value = float(text)
    if math.isinf(value):
        raise _Refused(f"{describe(text)} is beyond the range of a double")
    return value


def _deepest(value) -> int:
    """Nesting depth of ``value``, without recursion."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, (dict, list)):
            deepest = max(deepest, d)
            stack.extend((x, d + 1) for x in (v.values() if isinstance(v, dict) else v))
    return deepest


def load_json(text: str, source: str = "<string>", *, error: ErrorFactory = InputError) -> Any:
    """Plain data from JSON ``text`` under the limits of the module docstring."""
    if len(text) > MAX_BYTES:
        raise error(source, "", f"{len(text)} characters is more than the {MAX_BYTES} a JSON text may have")
    try:
        data = json.loads(
            text, object_pairs_hook=_pairs, parse_constant=_constant, parse_int=_integer, parse_float=_float
        )
    except _Refused as exc:
        raise error(source, "", str(exc)) from None
    except RecursionError:
        raise error(source, "", f"values nest deeper than {MAX_DEPTH} levels") from None
    except json.JSONDecodeError as exc:
        raise error(
            source, "", f"not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}"
        ) from None
    if _deepest(data) > MAX_DEPTH:
        raise error(source, "", f"values nest deeper than {MAX_DEPTH} levels")
    return data


def read_json(path: str | Path, *, what: str = "JSON file", limit: int = MAX_BYTES,
              error: ErrorFactory = InputError) -> Any:  # fmt: skip
    """Plain data of a JSON file: at most ``limit`` bytes, UTF-8, then :func:`load_json`."""
    return load_json(read_text(path, limit=limit, what=what, error=error), str(path), error=error)
