"""Names for imported bodies and cables: CASPR's display names made into unique identifiers."""

from __future__ import annotations

import re

from drake_cable.model.schema import WORLD


def identifier(display_name: str, fallback: str) -> str:
    """``"Upper Arm"`` → ``upper_arm``: lower case, runs of other characters → ``_``; the
    fallback (e.g. ``link_3``) when nothing is left; never ``world`` or a leading digit."""
    name = re.sub(r"[^0-9a-zA-Z]+", "_", display_name).strip("_").lower()
    if not name:
        return fallback
    if name == WORLD:
        return f"{name}_{fallback}"
    if name[0].isdigit():
        return f"{fallback}_{name}"
    return name


def unique_identifiers(display_names: list[str], fallbacks: list[str]) -> list[str]:
    """One identifier per display name; duplicates get their fallback appended (``cable_2``)."""
    names = [identifier(n, f) for n, f in zip(display_names, fallbacks)]
    counts: dict[str, int] = {}
    for name in names:
        counts[name] = counts.get(name, 0) + 1
    out = [name if counts[name] == 1 or name == fb else f"{name}_{fb}" for name, fb in zip(names, fallbacks)]
    seen: set[str] = set()
    for i, name in enumerate(out):  # a clash created by the suffixes themselves
        while name in seen:
            name = f"{name}_{i + 1}"
        seen.add(name)
        out[i] = name
    return out


def renamed(display_names: list[str], names: list[str]) -> list[str]:
    """``'Upper Arm' → upper_arm`` for every name that changed."""
    return [f"{d!r} → {n}" for d, n in zip(display_names, names) if d != n]
