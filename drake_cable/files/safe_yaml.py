"""Reading untrusted YAML: one loader for every YAML text the project reads (model files,
scenario and study files, ``--set`` values, the scenario text that crosses processes).

:func:`load_yaml` builds plain data (dict, list, str, int, float, bool, None) from YAML parse
events, with limits that make a hang impossible by construction (no timer): it refuses, each
as one error ``SOURCE: FIELD: what is wrong (line L)``,

* text longer than :data:`MAX_BYTES` (files: checked before reading, :func:`read_yaml`);
* nesting deeper than :data:`MAX_DEPTH`, counted as the events arrive (before any recursion)
  and through aliases;
* alias expansion: the document counted with every alias expanded must stay within
  :data:`MAX_NODES` values and :data:`MAX_CHARS` characters of text, so a 9⁹ alias chain stops
  after a few thousand events; recursive aliases and anchors defined twice are refused;
* duplicate keys (YAML's last-one-wins is never silent) and keys that are not plain values;
* tags (``!!python/object``, ``!!binary``, ``!Custom``, …): only plain YAML values;
* numbers that are not numbers: ``.nan``, literals beyond the range of a double (``1e400``),
  integers beyond 64 bits (400 digits), and ``017`` (15 in YAML 1.1, 17 in YAML 1.2).

Plain values follow the YAML 1.2 core schema (as JSON and Drake's C++ loader): ``1e5`` is a
number, ``yes``/``no``/``on``/``off``, ``1_000`` and ``1:30`` are text, ``.inf`` is infinity
(allowed here: the fields that accept an unbounded value say so). Merge keys ``<<`` are
supported (explicit keys win). Text must be UTF-8 (:mod:`drake_cable.files.text`). Values
quoted in messages are abbreviated (:func:`~drake_cable.files.text.describe`).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml
from yaml.events import (
    AliasEvent,
    DocumentStartEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
)

from drake_cable.errors import InputError
from drake_cable.files.text import ErrorFactory, describe, read_text

try:  # libyaml's parser (same events, 10x faster); the pure-Python one otherwise
    from yaml._yaml import CParser as _Parser
except ImportError:  # pragma: no cover

    class _Parser(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser):
        def __init__(self, text):
            yaml.reader.Reader.__init__(self, text)
            yaml.scanner.Scanner.__init__(self)
            yaml.parser.Parser.__init__(self)


__all__ = ["MAX_BYTES", "MAX_CHARS", "MAX_DEPTH", "MAX_NODES", "load_yaml", "read_yaml"]

#: Largest YAML text [bytes] (the bundled models and scenarios are below 5 kB, CASPR's largest
#: imported model below 100 kB).
MAX_BYTES = 1 << 20
#: Deepest nesting of lists and mappings (model files nest 7 deep, scenarios 5); as for XML.
MAX_DEPTH = 64
#: Most values in a document, every alias expanded.
MAX_NODES = 200_000
#: Most characters of text (scalars) in a document, every alias expanded.
MAX_CHARS = 4 << 20
_INT64 = 2**63 - 1
_STR = "tag:yaml.org,2002:str"
_ALLOWED_TAGS = {None, "!", _STR, "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"}

_NULL = {"", "~", "null", "Null", "NULL"}
_TRUE = {"true", "True", "TRUE"}
_FALSE = {"false", "False", "FALSE"}
_DECIMAL = re.compile(r"[-+]?[0-9]+")
_HEX_OCT = re.compile(r"0x[0-9a-fA-F]+|0o[0-7]+")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
_INF = re.compile(r"[-+]?\.(inf|Inf|INF)")
_NAN = re.compile(r"\.(nan|NaN|NAN)")
_MERGE = object()


class _Refused(Exception):
    def __init__(self, path: str, reason: str):
        self.path, self.reason = path, reason


def _line(event) -> str:
    mark = event.start_mark
    return f" (line {mark.line + 1})" if mark is not None else ""


class _Composer:
    """Plain data from parse events, under the limits of the module docstring."""

    def __init__(self, parser):
        self.parser = parser
        self.anchors: dict[str, tuple[Any, int, int, int]] = {}  # value, nodes, chars, height
        self.open: set[str] = set()
        self.nodes = 0
        self.chars = 0
        self.path: list[str] = []

    # -- bookkeeping

    def where(self) -> str:
        parts = self.path if len(self.path) <= 12 else [*self.path[:8], "…", *self.path[-3:]]
        out = ""
        for part in parts:
            out += part if part.startswith("[") or not out else f".{part}"
        return out

    def fail(self, reason: str, event=None):
        raise _Refused(self.where(), reason + (_line(event) if event is not None else ""))

    def count(self, nodes: int, chars: int, event) -> None:
        self.nodes += nodes
        self.chars += chars
        if self.nodes > MAX_NODES:
            self.fail(f"the document expands to more than {MAX_NODES} values (aliases included)", event)
        if self.chars > MAX_CHARS:
            self.fail(
                f"the document expands to more than {MAX_CHARS} characters of text (aliases included)", event
            )

    # -- the document

    def document(self) -> Any:
        p = self.parser
        p.get_event()  # stream start
        if p.check_event(StreamEndEvent):
            return None
        p.get_event()  # document start
        value, _ = self.node(1)
        p.get_event()  # document end
        if p.check_event(DocumentStartEvent):
            self.path = []
            self.fail("the text holds more than one YAML document", p.peek_event())
        return value

    def node(self, depth: int) -> tuple[Any, int]:
        """(value, height) of the next node at nesting ``depth``."""
        p = self.parser
        if p.check_event(AliasEvent):
            event = p.get_event()
            if event.anchor in self.open:
                self.fail(
                    f"the alias *{event.anchor} refers to a value that contains it (a recursive value)", event
                )
            if event.anchor not in self.anchors:
                self.fail(f"the alias *{event.anchor} has no anchor &{event.anchor} before it", event)
            value, nodes, chars, height = self.anchors[event.anchor]
            self.count(nodes, chars, event)
            if depth - 1 + height > MAX_DEPTH:
                self.fail(
                    f"through the alias *{event.anchor}, values nest deeper than {MAX_DEPTH} levels", event
                )
            return value, height
        event = p.peek_event()
        if depth > MAX_DEPTH:
            self.fail(f"values nest deeper than {MAX_DEPTH} levels", event)
        anchor = event.anchor
        if anchor is not None:
            if anchor in self.anchors or anchor in self.open:
                self.fail(f"the anchor &{anchor} is defined twice", event)
            self.open.add(anchor)
        nodes, chars = self.nodes, self.chars
        if isinstance(event, ScalarEvent):
            value, height = self.scalar(p.get_event()), 1
        elif isinstance(event, SequenceStartEvent):
            value, height = self.sequence(depth)
        elif isinstance(event, MappingStartEvent):
            value, height = self.mapping(depth)
        else:  # pragma: no cover - the parser only yields the events above here
            self.fail(f"unexpected YAML event {type(event).__name__}", event)
        if anchor is not None:
            self.open.discard(anchor)
            self.anchors[anchor] = (value, self.nodes - nodes, self.chars - chars, height)
        return value, height

    def _tag(self, event) -> None:
        if event.tag not in _ALLOWED_TAGS:
            self.fail(
                f"the tag {describe(event.tag)} is not allowed (only plain YAML values are read)", event
            )

    def scalar(self, event) -> Any:
        self.count(1, len(event.value), event)
        self._tag(event)
        if event.tag is not None or event.style not in (None, ""):  # quoted, block or !!str: text
            return event.value
        return self.plain(event.value, event)

    def plain(self, text: str, event) -> Any:
        """A plain scalar by the YAML 1.2 core schema, with the refusals of the module docstring."""
        if text in _NULL:
            return None
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        if _DECIMAL.fullmatch(text):
            digits = text.lstrip("+-")
            if len(digits) > 1 and digits.startswith("0"):
                self.fail(f"{describe(text)} is octal in YAML 1.1 and decimal in YAML 1.2: write it without "
                          "the leading zero (or 0o... for octal)", event)  # fmt: skip
            if len(digits) > 19 or abs(int(text)) > _INT64:
                self.fail(f"the integer {describe(text)} is beyond 64 bits (write a float, e.g. 1e21)", event)
            return int(text)
        if _HEX_OCT.fullmatch(text):
            value = int(text, 0)
            if value > _INT64:
                self.fail(f"the integer {describe(text)} is beyond 64 bits", event)
            return value
        if _FLOAT.fullmatch(text):
            value = float(text)
            if math.isinf(value):
                self.fail(
                    f"{describe(text)} is beyond the range of a double (write .inf for infinity)", event
                )
            return value
        if _INF.fullmatch(text):
            return -math.inf if text.startswith("-") else math.inf
        if _NAN.fullmatch(text):
            self.fail(f"{text} (not a number) is not a value", event)
        return text

    def sequence(self, depth: int) -> tuple[list, int]:
        p = self.parser
        start = p.get_event()
        self.count(1, 0, start)
        self._tag(start)
        out: list = []
        height = 1
        while not p.check_event(SequenceEndEvent):
            self.path.append(f"[{len(out)}]")
            value, h = self.node(depth + 1)
            self.path.pop()
            out.append(value)
            height = max(height, h + 1)
        p.get_event()
        return out, height

    def _key(self) -> Any:
        p = self.parser
        event = p.peek_event()
        if isinstance(event, ScalarEvent):
            p.get_event()
            if event.value == "<<" and event.tag is None and event.style in (None, ""):
                self.count(1, 2, event)
                return _MERGE
            return self.scalar(event)
        if isinstance(event, AliasEvent) and isinstance(self.anchors.get(event.anchor, (None,))[0], str):
            p.get_event()
            value, nodes, chars, _ = self.anchors[event.anchor]
            self.count(nodes, chars, event)
            return value
        self.fail("a key must be a plain value (a name), not a list, a mapping or an alias of one", event)

    def mapping(self, depth: int) -> tuple[dict, int]:
        p = self.parser
        start = p.get_event()
        self.count(1, 0, start)
        self._tag(start)
        explicit: dict = {}
        merged: list[dict] = []
        height = 1
        while not p.check_event(MappingEndEvent):
            event = p.peek_event()
            key = self._key()
            name = (
                "<<" if key is _MERGE else (key if isinstance(key, str) and len(key) <= 60 else describe(key))
            )
            self.path.append(str(name))
            if key is not _MERGE and key in explicit:
                self.fail("duplicate key (YAML would silently keep only the last one)", event)
            value, h = self.node(depth + 1)
            height = max(height, h + 1)
            if key is _MERGE:
                sources = value if isinstance(value, list) else [value]
                if not all(isinstance(s, dict) for s in sources):
                    self.fail("a merge key << takes a mapping or a list of mappings", event)
                merged += sources
            else:
                explicit[key] = value
            self.path.pop()
        p.get_event()
        if not merged:
            return explicit, height
        out: dict = {}
        for source in reversed(merged):  # earlier sources win, then the explicit keys
            out.update(source)
        out.update(explicit)
        return out, height


def load_yaml(text: str, source: str = "<string>", *, error: ErrorFactory = InputError) -> Any:
    """Plain data from YAML ``text`` (None for an empty one), under the limits of the module
    docstring; ``source`` names the text in errors, raised through ``error(file, field, reason)``."""
    if len(text) > MAX_BYTES:
        raise error(source, "", f"{len(text)} characters is more than the {MAX_BYTES} a YAML text may have")
    composer = _Composer(_Parser(text))
    try:
        return composer.document()
    except _Refused as exc:
        raise error(source, exc.path, exc.reason) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = "; ".join(str(x) for x in (exc.context, exc.problem) if x)
        raise error(source, composer.where(), f"not valid YAML{where}: {what}") from None
    except yaml.YAMLError as exc:
        raise error(source, composer.where(), f"not valid YAML: {str(exc).splitlines()[0]}") from None


def read_yaml(
    path: str | Path, *, what: str = "YAML file", limit: int = MAX_BYTES, error: ErrorFactory = InputError
) -> Any:
    """Plain data of a YAML file: at most ``limit`` bytes, UTF-8, then :func:`load_yaml`."""
    return load_yaml(read_text(path, limit=limit, what=what, error=error), str(path), error=error)
