"""Untrusted JSON: duplicate keys, NaN/Infinity, huge numbers, deep nesting and broken text are
refused naming the source; ordinary JSON loads."""

import pytest

from drake_cable.errors import InputError
from drake_cable.files.safe_json import load_json, read_json
from drake_cable.files.safe_yaml import MAX_DEPTH


@pytest.mark.parametrize(
    "text, words",
    [
        ('{"a": 1, "a": 2}', "duplicate key 'a'"),
        ('{"a": NaN}', "NaN is not a JSON number"),
        ("[Infinity]", "Infinity is not a JSON number"),
        ("[1e400]", "beyond the range of a double"),
        ("[" + "9" * 400 + "]", "beyond 64 bits"),
        ("[" * 100_000 + "]" * 100_000, "nest deeper"),
        ("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), f"deeper than {MAX_DEPTH} levels"),
        ('{"a": ', "not valid JSON at line 1, column 7"),
        ("", "not valid JSON"),
    ],
)
def test_bad_json_is_refused(text, words):
    with pytest.raises(InputError) as info:
        load_json(text, "c.json")
    assert info.value.file == "c.json" and words in info.value.reason, info.value.reason


def test_json_loads_and_files_are_capped(tmp_path):
    assert load_json('{"a": [1, 2.5, null, true, "x"]}') == {"a": [1, 2.5, None, True, "x"]}
    p = tmp_path / "c.json"
    p.write_bytes(b'{"a": 1}')
    assert read_json(p) == {"a": 1}
    with pytest.raises(InputError, match="bytes is more than the 4 bytes"):
        read_json(p, limit=4)
    p.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(InputError, match="not UTF-8"):
        read_json(p)
