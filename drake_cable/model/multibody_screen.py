"""Screening a URDF/SDFormat/MJCF file before and while Drake's ``Parser`` reads it.

Drake's parser is robust C++, but it reads what the file names and, for some faults, only
warns and carries on with a replacement (an invalid ``<inertial>`` becomes a default 1 kg body;
a negative mass likewise). A model file must never load a robot other than the one it
describes, so before the parse (:func:`screen_file`):

* the file is read under the limits of every XML input (:mod:`drake_cable.model.safe_xml`);
* it must be self-contained: an ``<include>`` (SDFormat ``<include><uri>``, MJCF
  ``<include file>``) would make Drake read a file that was never screened;
* every number in it (attribute values and element text, token by token) must be a number:
  NaN and literals beyond a double (``1e400``) are refused, and so is any finite magnitude
  above :data:`NUMBER_MAX` (``1e308`` in a pose); ``inf`` stays (limits may be unbounded);

and while parsing (:func:`add_models`), Drake's warnings about replaced mass properties
(``mass``, ``inertia``) are errors; its other warnings (e.g. effort limits it does not
implement) pass as Drake prints them. Errors are reasons (text); the caller names the field.
"""

from __future__ import annotations

import logging
import math
import re
from contextlib import contextmanager
from pathlib import Path

from drake_cable.errors import ModelError
from drake_cable.files.text import describe
from drake_cable.model.safe_xml import read_xml

__all__ = ["NUMBER_MAX", "add_models", "screen_file"]

#: Largest finite magnitude of a number in a multibody file (SDFormat writes ±1e16 for
#: "no limit"; 1e308 is refused).
NUMBER_MAX = 1e20
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|[-+]?(inf|infinity|nan)", re.IGNORECASE)
#: Drake's parser warnings that mean it replaced what the file says.
_REPLACED = re.compile(r"inertia|mass", re.IGNORECASE)


def _bad_number(token: str) -> str | None:
    if not _NUMBER.fullmatch(token):
        return None
    value = float(token)
    if math.isnan(value):
        return f"{describe(token)} is not a number"
    if math.isinf(value) and "inf" not in token.lower():
        return f"{describe(token)} is beyond the range of a double"
    if math.isfinite(value) and abs(value) > NUMBER_MAX:
        return f"{describe(token)} is beyond ±{NUMBER_MAX:g}"
    return None


def screen_file(path: Path) -> str | None:
    """Why ``path`` may not be parsed (module docstring), or None."""
    try:
        root = read_xml(path)
    except ModelError as exc:
        return exc.reason
    for element in root.iter():
        if not isinstance(element.tag, str):
            continue
        tag = element.tag.rsplit("}", 1)[-1]
        if tag == "include":
            target = element.get("file") or element.findtext("uri") or ""
            return (
                f"<include> of {describe(target.strip())}: a multibody file must be self-contained (the "
                "included file would not be screened); inline the included model"
            )
        texts = [(f"<{tag} {key}>", value) for key, value in element.attrib.items()]
        texts.append((f"<{tag}>", element.text or ""))
        for where, text in texts:
            for token in text.split():
                reason = _bad_number(token)
                if reason is not None:
                    return f"{where}: {reason}"
    return None


class _Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record):
        self.messages.append(record.getMessage())


@contextmanager
def _drake_warnings():
    logger = logging.getLogger("drake")
    handler = _Collect()
    logger.addHandler(handler)
    try:
        yield handler.messages
    finally:
        logger.removeHandler(handler)


def add_models(parser, source: dict) -> tuple[list, str | None]:
    """``parser.AddModels(**source)`` → (model instances, why they may not be used or None);
    Drake's failures (exceptions, and its aborts, which pydrake raises as SystemExit) and its
    warnings about replaced mass properties are reasons."""
    with _drake_warnings() as warnings:
        try:
            instances = parser.AddModels(**source)
        except (Exception, SystemExit) as exc:  # noqa: BLE001 - Drake's message is the reason
            return [], f"Drake cannot parse it: {' '.join(str(exc).split())[:600]}"
    replaced = [w for w in warnings if _REPLACED.search(w)]
    if replaced:
        text = " ".join(replaced[0].split())
        return instances, f"Drake replaced what the file says ({text[:400]})"
    return instances, None
