"""Reading untrusted text files: a size cap checked before reading, strict UTF-8, and short
descriptions of values for error messages.

Every refusal is one error ``FILE: FIELD: what is wrong`` built by the caller's ``error``
factory (``error(file, field, reason)``, e.g. :class:`~drake_cable.errors.ModelError`; default
:class:`~drake_cable.errors.InputError`), so a model file fails as a model error and a scenario
as a scenario error, with the same words.
"""

from __future__ import annotations

import reprlib
from collections.abc import Callable
from pathlib import Path

from drake_cable.errors import InputError

__all__ = ["ErrorFactory", "check_size", "decode_utf8", "describe", "read_bytes", "read_text"]

#: ``error(file, field, reason)`` -> the exception to raise.
ErrorFactory = Callable[[str, str, str], Exception]

_repr = reprlib.Repr()
_repr.maxlevel = 3
_repr.maxlist = _repr.maxtuple = _repr.maxdict = _repr.maxset = 6
_repr.maxstring = _repr.maxother = 60
_repr.maxlong = 40
#: Longest description of a value in a message [characters].
DESCRIBE_MAX = 120


def describe(value) -> str:
    """``repr(value)``, short whatever the value (nested and long values abbreviated with ...,
    at most DESCRIBE_MAX characters): safe in an error message even for a huge or deeply nested
    value."""
    text = _repr.repr(value)
    return text if len(text) <= DESCRIBE_MAX else text[: DESCRIBE_MAX - 3] + "..."


def _too_large(size: int | None, limit: int, what: str) -> str:
    have = f"{size} bytes is more" if size is not None else "more"
    return f"{have} than the {limit} bytes ({limit / 2**20:g} MiB) a {what} may have"


def check_size(
    size: int, limit: int, source: str, *, what: str = "text", error: ErrorFactory = InputError
) -> None:
    """Refuse ``size`` [bytes or characters] above ``limit``."""
    if size > limit:
        raise error(source, "", _too_large(size, limit, what))


def read_bytes(
    path: str | Path, *, limit: int, what: str = "file", error: ErrorFactory = InputError
) -> bytes:
    """The bytes of ``path``, refused if larger than ``limit`` (checked before reading, and
    never more than ``limit + 1`` bytes read, whatever the file claims) or unreadable."""
    path = Path(path)
    try:
        if path.is_dir():
            raise error(str(path), "", f"is a folder, not a {what}")
        size = path.stat().st_size
        if size > limit:
            raise error(str(path), "", _too_large(size, limit, what))
        with path.open("rb") as stream:
            data = stream.read(limit + 1)
    except OSError as exc:
        raise error(str(path), "", f"cannot read the {what} ({exc.strerror or exc})") from None
    if len(data) > limit:
        raise error(str(path), "", _too_large(None, limit, what))
    return data


def decode_utf8(data: bytes, source: str, *, error: ErrorFactory = InputError) -> str:
    """``data`` as text: UTF-8 only (a UTF-8 byte-order mark is dropped). UTF-16/UTF-32 text,
    NUL bytes (binary data) and any invalid byte sequence are refused with the offset."""
    if data.startswith((b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")):
        raise error(source, "", "the file is UTF-32 text; only UTF-8 text is read")
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise error(source, "", "the file is UTF-16 text; only UTF-8 text is read")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data[:nul].count(b"\n") + 1
        raise error(
            source,
            "",
            f"a NUL byte at offset {nul} (line {line}): binary data or UTF-16/UTF-32 text; only UTF-8 text is read",
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise error(
            source, "", f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start} (line {line})"
        ) from None


def read_text(path: str | Path, *, limit: int, what: str = "file", error: ErrorFactory = InputError) -> str:
    """A UTF-8 text file of at most ``limit`` bytes (:func:`read_bytes`, :func:`decode_utf8`)."""
    return decode_utf8(read_bytes(path, limit=limit, what=what, error=error), str(path), error=error)
