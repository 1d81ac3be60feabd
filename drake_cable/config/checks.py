"""The value checks every settings dataclass uses: each returns a reason (text) when a value is
wrong, else None, so that a section's ``problems()`` lists ``(field, reason)`` pairs and the
scenario file names ``section.field`` once, where the setting is defined.

Numbers from YAML arrive as ``int`` or ``float`` (never ``bool``, which ``yaml_load_typed`` keeps
apart); NaN and ±inf are refused everywhere unless a check says otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from drake_cable.files.text import describe

__all__ = [
    "Problems",
    "finite",
    "finite_list",
    "integer",
    "number",
    "one_of",
    "positive",
]

#: (field, reason) pairs.
Problems = list[tuple[str, str]]


def number(value) -> bool:
    """A real number (not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def finite(value, low: float = -math.inf, high: float = math.inf, *, strict_low: bool = False) -> str | None:
    """A finite number in [low, high] (``strict_low``: above low)."""
    if not number(value) or not math.isfinite(value):
        return f"must be a finite number, got {describe(value)}"
    if (value <= low if strict_low else value < low) or value > high:
        lo = f"({low:g}" if strict_low else f"[{low:g}"
        return f"must be in {lo}, {high:g}], got {value:g}"
    return None


def positive(value, high: float = math.inf) -> str | None:
    """A finite number in (0, high]."""
    if number(value) and math.isfinite(value) and value <= 0.0:
        return f"must be positive, got {value:g}"
    return finite(value, 0.0, high, strict_low=True)


def integer(value, low: int = 0, high: int = 2**63 - 1) -> str | None:
    """An integer in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int):
        return f"must be an integer, got {describe(value)}"
    if not low <= value <= high:
        return f"must be an integer in [{low}, {high}], got {value}"
    return None


def one_of(value, names: Iterable[str], what: str = "value") -> str | None:
    """One of ``names``."""
    names = tuple(names)
    if value not in names:
        return f"unknown {what} {describe(value)} (known: {', '.join(names)})"
    return None


def finite_list(
    values, length: int | None = None, low: float = -math.inf, high: float = math.inf
) -> str | None:
    """A list of finite numbers in [low, high] (of ``length`` entries if given)."""
    if not isinstance(values, (list, tuple)):
        return f"must be a list of numbers, got {describe(values)}"
    if length is not None and len(values) != length:
        return f"must have {length} entries, got {len(values)}"
    for i, v in enumerate(values):
        reason = finite(v, low, high)
        if reason is not None:
            return f"entry {i} {reason}"
    return None
