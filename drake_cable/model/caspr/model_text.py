"""The text of an imported model file: a comment header, then the model as editable YAML.

Numbers are written with Python's shortest round-trip repr, so the file reloads to exactly the
floats the importer computed (±∞ as ``.inf``); vectors and attachments are flow lists on one
line, as in the bundled model files. Strings are double-quoted JSON strings (valid YAML).
"""

from __future__ import annotations

import json
import math
import re

_PLAIN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "~"}


def scalar(value) -> str:
    """One YAML scalar: a number (round-trip), a boolean, or a string (plain when safe)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        value = float(value)
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        if value == int(value) and abs(value) < 1e15:
            return str(int(value))
        text = repr(value)
        mantissa, _, exponent = text.partition("e")
        if exponent and "." not in mantissa:  # YAML 1.1 reads 1e-05 as a string, 1.0e-05 as a float
            text = f"{mantissa}.0e{exponent}"
        return text
    if isinstance(value, str):
        if _PLAIN.match(value) and value.lower() not in _RESERVED:
            return value
        return json.dumps(value, ensure_ascii=False)
    raise TypeError(f"no YAML scalar for {value!r}")


def flow(value) -> str:
    """A value on one line: lists as ``[a, b]``, mappings as ``{k: v}``."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{scalar(k)}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    return scalar(value)


def _block(data: dict, indent: int, lines: list[str]) -> None:
    pad = " " * indent
    for key, value in data.items():
        if isinstance(value, dict) and key != "pulley":
            lines.append(f"{pad}{scalar(key)}:")
            _block(value, indent + 2, lines)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            lines.append(f"{pad}{scalar(key)}:")
            for item in value:
                if key in ("route", "points"):
                    lines.append(f"{pad}  - {flow(item)}")
                    continue
                sub: list[str] = []
                _block(item, indent + 4, sub)
                lines.append(f"{pad}  - {sub[0].lstrip()}")
                lines.extend(sub[1:])
        else:
            lines.append(f"{pad}{scalar(key)}: {flow(value)}")


def model_text(header: list[str], data: dict) -> str:
    """The model file: ``header`` lines as comments, then ``data`` (the format's mapping) with a
    blank line between its top-level sections."""
    lines = [f"# {line}".rstrip() for line in header]
    for key, value in data.items():
        lines.append("")
        _block({key: value}, 0, lines)
    return "\n".join(lines) + "\n"
