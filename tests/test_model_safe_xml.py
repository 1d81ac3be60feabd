"""Hostile and broken XML is refused with one ModelError naming the file; CASPR's own kind of
DOCTYPE (an external DTD name, an ATTLIST subset) is read without fetching anything."""

import subprocess
import sys

import pytest

from drake_cable.errors import ModelError
from drake_cable.model.safe_xml import MAX_BYTES, MAX_DEPTH, MAX_ELEMENTS, parse_xml_bytes, read_xml

LAUGHS = (
    b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
    + b"".join(
        f'<!ENTITY lol{i} "{("&lol" + (str(i - 1) if i > 1 else "") + ";") * 10}">'.encode()
        for i in range(1, 10)
    )
    + b"]><lolz>&lol9;</lolz>"
)
HOSTILE = {
    "billion laughs": (LAUGHS, "declares the entity 'lol'"),
    "external entity": (
        b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY secret SYSTEM "file:///etc/passwd">]><x>&secret;</x>',
        "declares the entity 'secret'",
    ),
    "parameter entity": (
        b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY % remote SYSTEM "http://127.0.0.1:9/x.dtd"> %remote;]><x/>',
        "declares the entity 'remote'",
    ),
    "deep nesting": (b"<a>" * 100_000 + b"</a>" * 100_000, f"nest deeper than {MAX_DEPTH} levels"),
    "many elements": (b"<a>" + b"<b/>" * (MAX_ELEMENTS + 1) + b"</a>", f"more than {MAX_ELEMENTS} elements"),
    "huge": (b"<a>" + b" " * MAX_BYTES + b"</a>", f"more than the {MAX_BYTES}"),
    "not UTF-8": (
        b'<?xml version="1.0" encoding="utf-8"?><a>caf\xe9</a>',
        "not UTF-8 text: byte 0xe9 at offset 44 (line 1)",
    ),
    "another encoding": (b'<?xml version="1.0" encoding="ISO-8859-1"?><a/>', "names encoding 'ISO-8859-1'"),
    "UTF-16": ("<a/>".encode("utf-16"), "UTF-16"),
    "truncated": (b'<?xml version="1.0"?>\n<links>\n  <link_rigid num="1">', "not well-formed XML at line 3"),
    "two roots": (b"<a/><b/>", "not well-formed XML at line 1, column 5: junk after document element"),
    "empty": (b"", "not well-formed XML at line 1, column 1: no element found"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_and_broken_xml_is_refused_naming_the_file(tmp_path, case):
    data, words = HOSTILE[case]
    path = tmp_path / "model_cables.xml"
    path.write_bytes(data)
    with pytest.raises(ModelError) as info:
        read_xml(path)
    assert info.value.file == str(path) and words in info.value.reason, info.value.reason


def test_no_hostile_file_hangs_the_reader(tmp_path):
    """Every hostile case in one child process under one generous deadline."""
    for i, (data, _) in enumerate(HOSTILE.values()):
        (tmp_path / f"{i}.xml").write_bytes(data)
    script = (
        "import sys, pathlib\n"
        "from drake_cable.errors import ModelError\n"
        "from drake_cable.model.safe_xml import read_xml\n"
        "for p in sorted(pathlib.Path(sys.argv[1]).glob('*.xml')):\n"
        "    try:\n"
        "        read_xml(p)\n"
        "    except ModelError:\n"
        "        continue\n"
        "    raise SystemExit(f'{p} was accepted')\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_caspr_doctypes_are_read_and_nothing_is_fetched():
    external = b'<?xml version="1.0" encoding="utf-8"?>\n<!DOCTYPE cables SYSTEM "http://127.0.0.1:9/cables.dtd">\n<cables/>'
    attlist = b'<?xml version="1.0"?><!DOCTYPE cables [<!ATTLIST cable_set id ID #REQUIRED>]><cables><!-- c --><cable_set id="a"/></cables>'
    assert parse_xml_bytes(external).tag == "cables"
    root = parse_xml_bytes(attlist)
    assert [child.tag for child in root] == ["cable_set"]


def test_an_unreadable_file_is_named(tmp_path):
    with pytest.raises(ModelError, match="cannot read the XML model file"):
        read_xml(tmp_path / "missing.xml")
