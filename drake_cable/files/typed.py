"""Typed loading: plain data (from :func:`~drake_cable.files.safe_yaml.load_yaml`) checked
against a schema, then converted by Drake's ``yaml_load_typed``.

The schema is a dataclass or a Drake struct bound with ``DefAttributesUsingSerialize`` (its
``__fields__``), with fields of type float, int, bool, str, ``X | None``, ``list[X]``,
``dict[str, X]`` or another schema. :func:`check_schema` names the first wrong field as
``SOURCE: FIELD: what is wrong`` (an unknown field with the known ones, a value of the wrong
type) — Drake's own messages name neither the file nor the path. The checked data is then
handed to ``yaml_load_typed`` as YAML it wrote itself, so Drake parses nothing a user wrote.
Values (ranges) are checked by the settings' ``problems()``, not here.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any

import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_cable.errors import InputError
from drake_cable.files.text import ErrorFactory, describe

__all__ = ["check_schema", "load_typed", "schema_fields"]


def schema_fields(schema) -> dict[str, Any] | None:
    """``{name: type}`` of a schema class, or None if ``schema`` is not one."""
    if dataclasses.is_dataclass(schema) and isinstance(schema, type):
        hints = typing.get_type_hints(schema)
        return {f.name: hints.get(f.name, f.type) for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if isinstance(fields, tuple) and all(hasattr(f, "name") and hasattr(f, "type") for f in fields):
        return {f.name: f.type for f in fields}
    return None


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _type_name(t) -> str:
    names = {float: "a number", int: "an integer", bool: "true or false", str: "text"}
    if t in names:
        return names[t]
    if typing.get_origin(t) in (list, typing.List):  # noqa: UP006
        return "a list"
    return "a mapping"


def check_schema(data: Any, schema, source: str, *, error: ErrorFactory = InputError, path: str = "",
                 private_root: bool = False) -> None:  # fmt: skip
    """Raise ``error(source, FIELD, reason)`` for the first field of ``data`` that ``schema``
    does not have or whose value has the wrong type. ``private_root``: top-level keys starting
    with ``_`` are ignored (YAML templates, as Drake's loader does)."""
    _check(data, schema, source, error, path, private_root)


def _check(value, t, source, error, path, private_root=False) -> None:
    origin = typing.get_origin(t)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(t) if a is not type(None)]
        if value is None and len(args) < len(typing.get_args(t)):
            return
        if len(args) == 1:
            return _check(value, args[0], source, error, path)
        raise error(source, path, f"unsupported schema type {t}")  # pragma: no cover
    if origin in (list, typing.List):  # noqa: UP006
        if not isinstance(value, list):
            raise error(source, path, f"expected a list, got {describe(value)}")
        (item,) = typing.get_args(t) or (Any,)
        for i, v in enumerate(value):
            _check(v, item, source, error, f"{path}[{i}]")
        return
    if origin in (dict, typing.Dict):  # noqa: UP006
        if not isinstance(value, dict):
            raise error(source, path, f"expected a mapping, got {describe(value)}")
        _, item = typing.get_args(t) or (str, Any)
        for k, v in value.items():
            if not isinstance(k, str):
                raise error(source, path, f"keys must be names, got {describe(k)}")
            _check(v, item, source, error, _join(path, k))
        return
    if t is Any:
        return
    if t is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise error(source, path, f"expected a number, got {describe(value)}")
        return
    if t is int:
        if isinstance(value, bool) or not (
            isinstance(value, int) or (isinstance(value, float) and value.is_integer())
        ):
            raise error(source, path, f"expected an integer, got {describe(value)}")
        return
    if t is bool:
        if not isinstance(value, bool):
            raise error(source, path, f"expected true or false, got {describe(value)}")
        return
    if t is str:
        if not isinstance(value, str):
            hint = (
                " (quote it to make it text)"
                if isinstance(value, (int, float, bool)) or value is None
                else ""
            )
            raise error(source, path, f"expected text, got {describe(value)}{hint}")
        return
    fields = schema_fields(t)
    if fields is None:  # pragma: no cover - a schema type this checker does not know
        raise error(source, path, f"unsupported schema type {t}")
    if not isinstance(value, dict):
        what = "the file" if not path else "this section"
        raise error(
            source,
            path,
            f"expected a mapping of {what}'s fields ({', '.join(fields)}), got {describe(value)}",
        )
    for key, v in value.items():
        if private_root and isinstance(key, str) and key.startswith("_"):
            continue
        if key not in fields:
            raise error(source, _join(path, str(key)), f"unknown field (known: {', '.join(fields)})")
        _check(v, fields[key], source, error, _join(path, key))


def load_typed(data: Any, schema, source: str, *, defaults=None, error: ErrorFactory = InputError):
    """An instance of ``schema`` from checked plain ``data`` (a mapping; top-level ``_`` keys
    are templates and ignored), on top of ``defaults`` if given (only the fields in ``data``
    change)."""
    check_schema(data, schema, source, error=error, private_root=True)
    text = yaml.safe_dump({k: v for k, v in data.items() if not (isinstance(k, str) and k.startswith("_"))})
    try:
        return yaml_load_typed(schema=schema, data=text, defaults=defaults)
    except Exception as exc:  # noqa: BLE001 - after the check, Drake's refusals are ours to name
        raise error(source, "", f"{type(exc).__name__}: {describe(str(exc))}") from None
