"""The one YAML loader: plain data by the YAML 1.2 core schema, and every refusal (size,
nesting, alias expansion, duplicate keys, tags, numbers that are not numbers) as one error
naming the source, the field and the line — fast by construction, whatever the text."""

import math
import subprocess
import sys

import pytest

from drake_cable.errors import InputError, ModelError
from drake_cable.files.safe_yaml import MAX_BYTES, MAX_CHARS, MAX_DEPTH, MAX_NODES, load_yaml, read_yaml
from tests.fuzz_inputs import alias_bomb, nested


def refused(text, *words, error=InputError):
    with pytest.raises(error) as info:
        load_yaml(text, "f.yaml", error=error)
    message = str(info.value)
    assert message.startswith("f.yaml: ") and all(w in message for w in words), message
    assert len(message) < 400, message
    return info.value


def test_plain_values_follow_the_yaml_1_2_core_schema():
    data = load_yaml(
        "a: 1\nb: -2.5\nc: 1e5\nd: .inf\ne: -.Inf\nf: true\ng: False\nh: ~\ni: yes\nj: 1_000\nk: 1:30\n"
        "l: 0x1F\nm: 0o17\nn: '1'\no: 2001-12-14\np: [1, {q: r}]\ns: +3\n"
    )
    assert data == {
        "a": 1, "b": -2.5, "c": 1e5, "d": math.inf, "e": -math.inf, "f": True, "g": False, "h": None,
        "i": "yes", "j": "1_000", "k": "1:30", "l": 31, "m": 15, "n": "1", "o": "2001-12-14",
        "p": [1, {"q": "r"}], "s": 3,
    }  # fmt: skip
    assert load_yaml("") is None and load_yaml("# only a comment\n") is None


def test_anchors_aliases_and_merge_keys_within_bounds():
    data = load_yaml("_base: &b {kp: [1], kd: [2]}\nc: {<<: *b, kd: [3]}\nd: *b\n")
    assert data["c"] == {"kp": [1], "kd": [3]} and data["d"] == {"kp": [1], "kd": [2]}
    assert load_yaml("a: &x [1, 2]\nb: [*x, *x]\n")["b"] == [[1, 2], [1, 2]]


def test_the_alias_bomb_stops_at_the_expansion_bound():
    anchors, alias = alias_bomb()  # 9^9 elements
    error = refused(f"x: {anchors}\nname: {alias}\n", f"more than {MAX_NODES} values (aliases included)")
    assert error.field.startswith("x[")
    small, small_alias = alias_bomb(levels=5)
    many = ", ".join([small_alias] * 10)  # each 9^5: the total is what counts
    refused(f"x: {small}\ny: [{many}]\n", "aliases included")
    big = "x" * 100_000
    refused(f"a: &s {big}\nb: [{', '.join(['*s'] * 100)}]\n", f"more than {MAX_CHARS} characters")


def test_recursive_undefined_and_redefined_aliases():
    refused("a: &r [*r]\n", "a[0]", "recursive value")
    refused("a: *nowhere\n", "has no anchor")
    refused("a: &x 1\nb: &x 2\n", "b: the anchor &x is defined twice")


def test_nesting_is_refused_before_any_recursion():
    refused("m: " + nested(50_000, mapping=True), f"deeper than {MAX_DEPTH} levels")
    refused("m: " + nested(MAX_DEPTH - 1), "m[0]")  # the root, 63 lists and the number: 65 levels
    assert load_yaml("m: " + nested(MAX_DEPTH - 2)) is not None
    refused("a: &d " + nested(40) + "\nb: " + "[" * 30 + "*d" + "]" * 30, "through the alias *d")
    refused(nested(50_000), "")


def test_duplicate_keys_and_complex_keys():
    refused("a: 1\nb: 2\na: 3\n", "a: duplicate key", "(line 3)")
    refused("x: {mass: 1, mass: 1}\n", "x.mass: duplicate key")
    refused("? [a]\n: 1\n", "a key must be a plain value")
    assert load_yaml("a: 1\nb: {a: 2}\n") == {"a": 1, "b": {"a": 2}}  # the same key in two mappings


def test_tags_are_refused():
    for tag in (
        "!!python/object/apply:os.system ['true']",
        "!!binary aGk=",
        "!Custom 5",
        "!!set {a}",
        "!!timestamp x",
    ):
        refused(f"a: {tag}\n", "a: the tag", "is not allowed")
    assert load_yaml("a: !!str 5\n") == {"a": "5"}


def test_numbers_that_are_not_numbers():
    refused("a: [1, .nan]\n", "a[1]: .nan (not a number)")
    refused("a: 1e400\n", "beyond the range of a double")
    refused("a: " + "9" * 400 + "\n", "beyond 64 bits")
    refused("a: 9223372036854775808\n", "beyond 64 bits")
    assert load_yaml("a: 9223372036854775807\n") == {"a": 2**63 - 1}
    refused("a: 017\n", "octal in YAML 1.1 and decimal in YAML 1.2")
    assert load_yaml("a: 0\nb: -0\nc: 0.017\n") == {"a": 0, "b": 0, "c": 0.017}


def test_syntax_errors_size_and_documents():
    refused("a: [1,\n", "a: not valid YAML at line 2")
    refused("a: b: c\n", "not valid YAML at line 1, column 5")
    refused("a: 1\n---\nb: 2\n", "more than one YAML document")
    refused("a: \x07\n", "not valid YAML")
    refused("#" * (MAX_BYTES + 1), f"more than the {MAX_BYTES}")


def test_the_error_type_is_the_callers():
    error = refused("a: .nan\n", "a:", error=ModelError)
    assert isinstance(error, ModelError) and error.file == "f.yaml" and error.field == "a"


def test_files_are_read_under_the_caps(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_bytes(b"a: 1\n")
    assert read_yaml(p) == {"a": 1}
    p.write_bytes("a: 'é'\n".encode("utf-16"))
    with pytest.raises(InputError, match="m.yaml: the file is UTF-16 text"):
        read_yaml(p)
    p.write_bytes(b"# " + b"x" * MAX_BYTES)
    with pytest.raises(InputError, match="bytes is more than the"):
        read_yaml(p)
    with pytest.raises(InputError, match="cannot read the YAML file"):
        read_yaml(tmp_path / "missing.yaml")
    with pytest.raises(InputError, match="is a folder"):
        read_yaml(tmp_path)


def test_no_hostile_text_hangs_the_loader():
    """Every hostile text of this module in one child process under one generous deadline."""
    script = (
        "from drake_cable.files.safe_yaml import load_yaml\n"
        "from drake_cable.errors import InputError\n"
        "from tests.fuzz_inputs import alias_bomb, nested\n"
        "a, x = alias_bomb(levels=12)\n"
        "texts = [f'x: {a}\\ny: {x}', 'm: ' + nested(200000), 'm: ' + nested(200000, mapping=True),\n"
        "         'a: &s ' + 'x' * 900000 + '\\nb: [' + ', '.join(['*s'] * 5000) + ']']\n"
        "for t in texts:\n"
        "    try:\n"
        "        load_yaml(t)\n"
        "    except InputError:\n"
        "        continue\n"
        "    raise SystemExit('accepted')\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
