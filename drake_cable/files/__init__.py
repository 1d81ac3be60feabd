"""Untrusted input text: the one loading path of every YAML and JSON text the project reads
(model, scenario and study files, ``--set`` values, checkpoints), with the caps of
docs/choices.md ("Inputs"): size, UTF-8, nesting, alias expansion, duplicate keys, tags and
numbers that are not numbers, each refused as ``FILE: FIELD: what is wrong``.

* :mod:`~drake_cable.files.text`: size caps, strict UTF-8, short value descriptions;
* :mod:`~drake_cable.files.safe_yaml`: YAML → plain data; :mod:`~drake_cable.files.safe_json`:
  JSON → plain data;
* :mod:`~drake_cable.files.typed`: plain data → a settings dataclass, checked field by field.

(XML model inputs: :mod:`drake_cable.model.safe_xml`, with the same style of limits.)
"""

from drake_cable.files.safe_json import load_json, read_json
from drake_cable.files.safe_yaml import load_yaml, read_yaml
from drake_cable.files.text import decode_utf8, describe, read_bytes, read_text
from drake_cable.files.typed import check_schema, load_typed

__all__ = [
    "check_schema",
    "decode_utf8",
    "describe",
    "load_json",
    "load_typed",
    "load_yaml",
    "read_bytes",
    "read_json",
    "read_text",
    "read_yaml",
]
