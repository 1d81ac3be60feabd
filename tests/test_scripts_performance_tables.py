"""scripts/performance_tables.py: the robots table of docs/performance.md comes from the models,
and the committed page is what the script writes."""

import importlib.util
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location(
    "performance_tables", REPO / "scripts" / "performance_tables.py"
)
performance_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(performance_tables)


def test_the_sizes_are_the_models():
    sizes = performance_tables.robot_sizes()
    assert (sizes["bmarm"]["n"], sizes["bmarm"]["m"], sizes["bmarm"]["p"]) == (4, 6, 0)
    assert (sizes["spiderarm"]["n"], sizes["spiderarm"]["m"], sizes["spiderarm"]["p"]) == (12, 8, 6)
    assert (sizes["fastkit_planar"]["n"], sizes["fastkit_planar"]["m"], sizes["fastkit_planar"]["p"]) == (
        7,
        4,
        4,
    )


def test_the_committed_page_is_up_to_date():
    assert performance_tables.main(["--check"]) == 0
    text = (REPO / "docs" / "performance.md").read_text()
    assert performance_tables.robots_table() in text


def test_a_missing_marker_is_named():
    with pytest.raises(ValueError, match="robots:begin"):
        performance_tables.replace_between("no markers", "robots", "x")
    assert (
        performance_tables.replace_between("a\n<!-- t:begin -->\nold\n<!-- t:end -->\nb", "t", "new")
        == "a\n<!-- t:begin -->\nnew\n<!-- t:end -->\nb"
    )
