"""Typed access to the elements of a CASPR XML file, with errors that name the element.

Every failure raises :class:`CasprImportError` (a :class:`~drake_cable.errors.ModelError`)
whose message is ``FILE: ELEMENT: reason``, the element written as a path below the file's
root element, XPath-like: ``links/link_rigid[2]/joint/@q_min`` (indices count siblings of the
same tag from 1; a cable or operational set is named by its id:
``cable_set[@id='WORKING']/cable_ideal[3]``).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ElementTree
from typing import NoReturn

import numpy as np

from drake_cable.errors import ModelError


class CasprImportError(ModelError):
    """A CASPR model cannot be imported: ``file`` is the XML file, ``field`` the element path
    and ``reason`` why (a fault in the file, or something the model format cannot express)."""


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^[+-]?(inf|Inf|INF)$")


def parse_number(text: str, *, allow_inf: bool = False) -> float | None:
    """The float a CASPR number token means (decimal, optional exponent; ``Inf`` only where
    allowed), or None."""
    if not _NUMBER.match(text):
        return None
    value = float(text)
    if math.isinf(value) and (not allow_inf or "inf" not in text.lower()):  # 1e400: not a number
        return None
    return value


class XmlNode:
    """One element of a CASPR file: its tag, attributes, text and children, and its path."""

    def __init__(self, element: ElementTree.Element, path: str, file: str):
        self.element = element
        self.path = path
        self.file = file

    @property
    def tag(self) -> str:
        return self.element.tag

    def _below(self, step: str) -> str:
        return f"{self.path}/{step}" if self.path else step

    def fail(self, reason: str, attribute: str | None = None) -> NoReturn:
        where = self.path or self.tag  # the root element is named by its tag
        raise CasprImportError(self.file, f"{where}/@{attribute}" if attribute else where, reason)

    def children(self, tag: str | None = None) -> list[XmlNode]:
        """The child elements (of one tag, or all), each with its indexed path."""
        counts: dict[str, int] = {}
        out = []
        for child in self.element:
            if not isinstance(child.tag, str):  # comments, processing instructions
                continue
            counts[child.tag] = counts.get(child.tag, 0) + 1
            if tag is None or child.tag == tag:
                out.append(XmlNode(child, self._below(f"{child.tag}[{counts[child.tag]}]"), self.file))
        return out

    def optional_child(self, tag: str) -> XmlNode | None:
        """The one child ``tag`` (path without an index), None if absent; two or more fail."""
        found = [c for c in self.element if c.tag == tag]
        if len(found) > 1:
            self.fail(f"more than one <{tag}> ({len(found)})")
        return XmlNode(found[0], self._below(tag), self.file) if found else None

    def child(self, tag: str) -> XmlNode:
        """The one required child ``tag``."""
        node = self.optional_child(tag)
        if node is None:
            self.fail(f"missing <{tag}>")
        return node

    def has(self, attribute: str) -> bool:
        return attribute in self.element.attrib

    def attribute(self, name: str, default: str | None = None) -> str:
        value = self.element.get(name)
        if value is None:
            if default is None:
                self.fail("missing attribute", name)
            return default
        return value.strip()

    def text(self) -> str:
        text = (self.element.text or "").strip()
        if not text:
            self.fail("empty element (a value is required)")
        return text

    def _numbers(self, tokens: list[str], count: int | None, allow_inf: bool, attribute: str | None):
        values = [parse_number(t, allow_inf=allow_inf) for t in tokens]
        bad = [t for t, v in zip(tokens, values) if v is None]
        if bad:
            kind = "numbers" if allow_inf else "finite numbers"
            self.fail(f"expected {kind}, got {bad[0]!r}", attribute)
        if count is not None and len(values) != count:
            self.fail(f"expected {count} numbers, got {len(values)} ({' '.join(tokens)!r})", attribute)
        return np.array(values, dtype=float)

    def vector(self, count: int | None = 3, *, allow_inf: bool = False) -> np.ndarray:
        """The element's text as ``count`` whitespace-separated numbers."""
        return self._numbers(self.text().split(), count, allow_inf, None)

    def number(self, *, allow_inf: bool = False) -> float:
        return float(self.vector(1, allow_inf=allow_inf)[0])

    def attribute_vector(self, name: str, count: int, *, allow_inf: bool = False) -> np.ndarray | None:
        """An attribute's numbers (``count`` of them), None when the attribute is absent or empty."""
        value = self.element.get(name)
        if value is None or not value.strip():
            return None
        return self._numbers(value.split(), count, allow_inf, name)

    def child_vector(self, tag: str, count: int = 3, *, allow_inf: bool = False) -> np.ndarray:
        return self.child(tag).vector(count, allow_inf=allow_inf)

    def child_number(self, tag: str, *, allow_inf: bool = False) -> float:
        return self.child(tag).number(allow_inf=allow_inf)


def root_node(element: ElementTree.Element, file: str, expected_tag: str) -> XmlNode:
    """The root element as an :class:`XmlNode` (its children's paths start below it), which
    must be ``expected_tag``."""
    node = XmlNode(element, "", file)
    if element.tag != expected_tag:
        raise CasprImportError(
            file, element.tag, f"the root element must be <{expected_tag}>, got <{element.tag}>"
        )
    return node
