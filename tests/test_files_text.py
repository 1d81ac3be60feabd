"""Input text: a size cap checked before reading, strict UTF-8 (UTF-16/32, NUL bytes, invalid
bytes refused with the offset), short value descriptions, and the error type of the caller."""

import pytest

from drake_cable.errors import MAX_MESSAGE, DrakeCableError, InputError, ModelError, ScenarioError
from drake_cable.files.text import decode_utf8, describe, read_bytes, read_text


@pytest.mark.parametrize(
    "data, words",
    [
        ("name: é".encode("utf-16"), "UTF-16 text"),
        ("name: é".encode("utf-32"), "UTF-32 text"),
        ("name: é".encode("utf-16-le"), "a NUL byte at offset 1 (line 1)"),
        (b"a: 1\nb: caf\xe9\n", "not UTF-8 text: byte 0xe9 at offset 11 (line 2)"),
        (b"a: \xed\xa0\x80", "not UTF-8 text: byte 0xed at offset 3"),
        (b"a: \xc1\xa1", "not UTF-8 text: byte 0xc1"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "a NUL byte"),
    ],
)
def test_text_that_is_not_utf8_is_refused(data, words):
    with pytest.raises(ModelError) as info:
        decode_utf8(data, "m.yaml", error=ModelError)
    assert info.value.file == "m.yaml" and words in info.value.reason, info.value.reason


def test_utf8_with_or_without_a_byte_order_mark():
    assert decode_utf8(b"\xef\xbb\xbfa: \xc3\xa9", "m") == "a: é"
    assert decode_utf8(b"a: 1", "m") == "a: 1"


def test_size_is_checked_before_reading(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_bytes(b"x" * 101)
    with pytest.raises(InputError, match="101 bytes is more than the 100 bytes"):
        read_bytes(p, limit=100, what="model file")
    assert read_text(p, limit=101) == "x" * 101
    with pytest.raises(ScenarioError, match="cannot read the scenario file"):
        read_text(tmp_path / "none.yaml", limit=10, what="scenario file", error=ScenarioError.at)


def test_values_in_messages_are_short():
    huge = [[list(range(10_000))] * 100] * 100
    text = describe(huge)
    assert len(text) < 200 and "..." in text
    assert len(describe("x" * 10**6)) < 100
    assert describe(5) == "5"


def test_every_error_message_is_capped():
    error = DrakeCableError("x" * 10 * MAX_MESSAGE)
    assert len(str(error)) <= MAX_MESSAGE and " … " in str(error)
    assert len(str(ModelError("f", "a", "y" * 10**6))) <= MAX_MESSAGE
