"""Typed loading: the first field of the wrong name or type is named with the file and its path
(Drake's own messages name neither); checked data becomes the dataclass, Drake structs included."""

from dataclasses import dataclass, field

import pytest
from pydrake.systems.analysis import SimulatorConfig

from drake_cable.errors import InputError
from drake_cable.files.typed import check_schema, load_typed, schema_fields


@dataclass
class Inner:
    k1: float = 1.0
    enabled: bool = True


@dataclass
class Outer:
    name: str = ""
    count: int = 1
    gains: list[float] = field(default_factory=lambda: [1.0])
    limit: float | None = None
    pairs: list[list[str]] = field(default_factory=list)
    inner: Inner = field(default_factory=Inner)
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)


@pytest.mark.parametrize(
    "data, field_, words",
    [
        ({"nmae": "x"}, "nmae", "unknown field (known: name, count, gains"),
        ({"count": 1.5}, "count", "expected an integer, got 1.5"),
        ({"count": True}, "count", "expected an integer, got True"),
        ({"gains": "abc"}, "gains", "expected a list, got 'abc'"),
        ({"gains": [1, "x"]}, "gains[1]", "expected a number, got 'x'"),
        ({"limit": [1]}, "limit", "expected a number, got [1]"),
        ({"name": 5}, "name", "expected text, got 5 (quote it"),
        ({"pairs": [["a", 3]]}, "pairs[0][1]", "expected text"),
        ({"inner": 5}, "inner", "expected a mapping of this section's fields (k1, enabled), got 5"),
        ({"inner": {"enabled": "yes"}}, "inner.enabled", "expected true or false, got 'yes'"),
        ({"inner": {"k2": 1}}, "inner.k2", "unknown field (known: k1, enabled)"),
        ({"simulator": {"max_step_size": "fast"}}, "simulator.max_step_size", "expected a number"),
        ({"simulator": {"schem": 1}}, "simulator.schem", "unknown field (known: integration_scheme"),
        ({"gains": list(range(100_000)) + ["x"]}, "gains[100000]", "expected a number"),
    ],
)
def test_the_first_wrong_field_is_named(data, field_, words):
    with pytest.raises(InputError) as info:
        check_schema(data, Outer, "f.yaml")
    assert info.value.field == field_ and words in info.value.reason, str(info.value)
    assert len(str(info.value)) < 400


def test_checked_data_becomes_the_dataclass():
    value = load_typed(
        {
            "_template": {"x": 1},
            "count": 3.0,
            "gains": [1, 2.5],
            "inner": {"k1": 2},
            "simulator": {"max_step_size": 0.0005},
        },
        Outer,
        "f.yaml",
    )
    assert value.count == 3 and value.gains == [1.0, 2.5] and value.inner.k1 == 2.0 and value.inner.enabled
    assert value.simulator.max_step_size == 0.0005 and value.limit is None
    defaults = Outer(name="base", count=7)
    changed = load_typed({"inner": {"enabled": False}}, Outer, "override", defaults=defaults)
    assert (
        changed.name == "base" and changed.count == 7 and not changed.inner.enabled and defaults.inner.enabled
    )


def test_schema_fields_of_dataclasses_and_drake_structs():
    assert list(schema_fields(Inner)) == ["k1", "enabled"]
    assert "integration_scheme" in schema_fields(SimulatorConfig)
    assert schema_fields(int) is None
