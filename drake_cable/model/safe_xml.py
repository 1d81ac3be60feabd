"""Reading untrusted XML files safely: size, encoding, entity, nesting and element-count limits.

Model inputs in XML (CASPR's model files, and the URDF/SDFormat/MJCF files Drake parses) may
come from anywhere. :func:`read_xml` refuses, quickly and with one
:class:`~drake_cable.errors.ModelError` naming the file, whatever could hang the reader or
reach outside the file:

* a file larger than :data:`MAX_BYTES` (checked before it is read);
* text that is not UTF-8, with the checks of every input text
  (:func:`drake_cable.files.text.decode_utf8`: UTF-16/32, NUL bytes, invalid bytes), or an XML
  declaration naming another encoding;
* entity declarations of any kind (billion laughs, quadratic blow-up, external entities):
  parsed by ``defusedxml`` with ``forbid_entities`` and ``forbid_external``; a DOCTYPE that
  only names an external DTD (as CASPR's files do) is allowed and never fetched;
* nesting deeper than :data:`MAX_DEPTH` or more than :data:`MAX_ELEMENTS` elements (counted
  while parsing, so the parse stops at the limit);
* XML that is not well formed (truncated files, stray bytes), with the line and column.

Comments and processing instructions are dropped. Nothing here touches Drake.
"""

from __future__ import annotations

import io
import re
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import defusedxml
import defusedxml.ElementTree as SafeElementTree

from drake_cable.errors import ModelError
from drake_cable.files.text import check_size, decode_utf8, describe, read_bytes

#: Largest XML file read [bytes] (CASPR's largest model file is 87 kB).
MAX_BYTES = 4 * 1024 * 1024
#: Deepest element nesting accepted (CASPR's files nest 6 deep, URDF/SDFormat ~8); the same
#: bound as for YAML (:data:`drake_cable.files.safe_yaml.MAX_DEPTH`).
MAX_DEPTH = 64
#: Most elements accepted in one file.
MAX_ELEMENTS = 200_000

_DECLARATION = re.compile(rb"^\s*<\?xml[^>]*?encoding\s*=\s*[\"']([A-Za-z0-9._-]+)[\"']")
_UTF8_NAMES = ("utf-8", "utf8", "us-ascii", "ascii")


def _check_encoding(path: str, data: bytes) -> None:
    """UTF-8 only (the checks of every input text, :func:`~drake_cable.files.text.decode_utf8`),
    and no XML declaration naming another encoding."""
    decode_utf8(data, path, error=ModelError)
    match = _DECLARATION.match(data.removeprefix(b"\xef\xbb\xbf")[:200])
    if match and match.group(1).decode("ascii").lower() not in _UTF8_NAMES:
        raise ModelError(
            path, "", f"the XML declaration names encoding {match.group(1).decode()!r}; only UTF-8 is read"
        )


def parse_xml_bytes(data: bytes, path: str = "<string>") -> ElementTree.Element:
    """Parse XML bytes under the limits of this module; ``path`` names the source in errors."""
    check_size(len(data), MAX_BYTES, path, what="XML model file", error=ModelError)
    _check_encoding(path, data)
    depth = 0
    elements = 0
    root = None
    try:
        events = SafeElementTree.iterparse(
            io.BytesIO(data),
            events=("start", "end"),
            forbid_dtd=False,
            forbid_entities=True,
            forbid_external=True,
        )
        for event, element in events:
            if event == "end":
                depth -= 1
                continue
            depth += 1
            elements += 1
            if root is None:
                root = element
            if depth > MAX_DEPTH:
                raise ModelError(
                    path, "", f"elements nest deeper than {MAX_DEPTH} levels (at <{element.tag}>)"
                )
            if elements > MAX_ELEMENTS:
                raise ModelError(path, "", f"more than {MAX_ELEMENTS} elements")
    except defusedxml.EntitiesForbidden as exc:
        raise ModelError(
            path,
            "",
            f"declares the entity {describe(exc.name)}: entity declarations are refused (entity expansion attacks)",
        ) from None
    except defusedxml.ExternalReferenceForbidden as exc:
        raise ModelError(
            path, "", f"refers to the external resource {describe(exc.sysid)}: refused"
        ) from None
    except defusedxml.DefusedXmlException as exc:
        raise ModelError(path, "", f"refused XML construct: {exc}") from None
    except ElementTree.ParseError as exc:
        line, column = exc.position
        message = str(exc).split(":")[0]
        raise ModelError(
            path, "", f"not well-formed XML at line {line}, column {column + 1}: {message}"
        ) from None
    if root is None:
        raise ModelError(path, "", "no XML element in the file")
    return root


def read_xml(path: str | Path) -> ElementTree.Element:
    """Read and parse an XML file under the limits of this module; errors name the file."""
    data = read_bytes(path, limit=MAX_BYTES, what="XML model file", error=ModelError)
    return parse_xml_bytes(data, str(Path(path)))
