"""docs/architecture.md describes the layers tests/test_architecture.py enforces."""

import re
from pathlib import Path

from tests.test_architecture import LAYERS

DOC = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"


def documented_layers() -> list[list[str]]:
    text = DOC.read_text()
    table = text.split("<!-- layers: begin -->")[1].split("<!-- layers: end -->")[0]
    rows = [line for line in table.splitlines() if re.match(r"\| \d+ \|", line)]
    return [re.findall(r"`([a-z_]+)`", row.split("|")[2]) for row in rows]


def test_the_documented_layers_are_the_enforced_ones():
    assert documented_layers() == LAYERS


def test_the_picture_is_there():
    assert (DOC.parent / "architecture.png").stat().st_size > 50_000
