"""Scenario files: which robot, which trajectory, controller settings, mode.

A scenario is YAML read under the limits of :mod:`drake_cable.files.safe_yaml` (size, UTF-8,
nesting, aliases, duplicate keys, numbers), checked field by field against
:class:`~drake_cable.config.scenario.Scenario` (and the section dataclasses of
:mod:`drake_cable.config`) and converted by ``pydrake.common.yaml.yaml_load_typed``
(:func:`drake_cable.files.typed.load_typed`); :func:`load_scenario` then checks every value
and reports any problem as one :class:`~drake_cable.errors.ScenarioError` naming the file and
the field. Unknown fields are errors (a typo never passes silently).

Shipped scenarios live in ``diagrams/``; ``load_scenario("bmarm_star")`` finds them by name.
Scenarios cross process boundaries as YAML text (:func:`scenario_to_yaml`,
:func:`scenario_from_yaml`): Drake's settings structs inside them do not pickle.
"""

from __future__ import annotations

from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from drake_cable.config.scenario import Scenario, ThetaConfig
from drake_cable.errors import ScenarioError
from drake_cable.files.safe_yaml import load_yaml, read_yaml
from drake_cable.files.text import describe
from drake_cable.files.typed import load_typed

__all__ = [
    "Scenario",
    "ThetaConfig",
    "apply_overrides",
    "load_scenario",
    "parse_scenario",
    "resolve_scenario_path",
    "scenario_directory",
    "scenario_from_yaml",
    "scenario_to_dict",
    "scenario_to_yaml",
    "shipped_scenarios",
]

_SCENARIO_DIR = Path(__file__).resolve().parents[1] / "diagrams"


def scenario_directory() -> Path:
    """The folder holding the shipped scenario files."""
    if _SCENARIO_DIR.is_dir():
        return _SCENARIO_DIR
    try:  # installed (non-editable): shipped as the drake_cable_scenarios package
        import drake_cable_scenarios  # a data package, present only in a non-editable install

        return Path(drake_cable_scenarios.__file__).parent
    except ImportError:  # pragma: no cover
        return _SCENARIO_DIR


def shipped_scenarios() -> list[str]:
    """Names of the shipped scenario files (study files, which list ``cases``, excluded)."""
    names = []
    for p in sorted(scenario_directory().glob("*.yaml")):
        data = read_yaml(p, what="scenario file", error=ScenarioError.at)
        if isinstance(data, dict) and "cases" not in data:
            names.append(p.stem)
    return names


def resolve_scenario_path(name_or_path: str | Path) -> Path:
    """A file path, or the shipped scenario of that name."""
    path = Path(name_or_path)
    if path.exists():
        return path
    candidate = scenario_directory() / f"{name_or_path}.yaml"
    if path.suffix == "" and candidate.is_file():
        return candidate
    shipped = shipped_scenarios()
    raise ScenarioError(
        f"{describe(str(name_or_path))}: no such scenario file (shipped scenarios: {', '.join(shipped)})"
    )


def _scenario_from_data(data, source: str) -> Scenario:
    """A checked scenario from plain data of the file ``source``."""
    if data is None:
        raise ScenarioError.at(source, "", "the file is empty (a scenario is a mapping of settings)")
    scenario = load_typed(data, Scenario, source, error=ScenarioError.at)
    scenario.source = source if Path(source).exists() else ""
    scenario.name = scenario.name or Path(source).stem
    return scenario.check(source)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """A checked scenario from YAML text (``source`` names it in messages and locates relative
    robot paths when it is a file)."""
    return _scenario_from_data(load_yaml(text, source, error=ScenarioError.at), source)


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load and check a scenario file (or a shipped scenario by name)."""
    path = resolve_scenario_path(name_or_path)
    return _scenario_from_data(read_yaml(path, what="scenario file", error=ScenarioError.at), str(path))


def apply_overrides(s: Scenario, overrides: list[str]) -> Scenario:
    """A copy of ``s`` with ``KEY=VALUE`` settings applied, KEY a dotted path into the scenario
    file's fields and VALUE in YAML (``controller.avoidance_form=caspr``, ``theta.beta=0.01``,
    ``controller.kp=[100]``). The result is checked like a loaded file; a bad key or value raises
    a :class:`ScenarioError` that names the override."""
    for item in overrides:
        key, sep, value = item.partition("=")
        parts = key.strip().split(".")
        label = f"override {describe(item)}"
        if not sep or not all(parts):
            raise ScenarioError(f"{label}: expected KEY=VALUE, e.g. theta.beta=0.01")
        nested = load_yaml(value, label, error=ScenarioError.at) if value.strip() else None
        for part in reversed(parts):
            nested = {part: nested}
        s = load_typed(nested, Scenario, label, defaults=s, error=ScenarioError.at)
        problems = s.problems()
        if problems:
            raise ScenarioError.at(label, *problems[0])
    return s.check(s.source or s.name)


def scenario_to_yaml(s: Scenario) -> str:
    """The scenario as YAML text (every field, Drake's structs included)."""
    return yaml_dump_typed(s)


def scenario_from_yaml(text: str) -> Scenario:
    """The inverse of :func:`scenario_to_yaml` (``source`` kept as it was), read like a file."""
    data = load_yaml(text, "<scenario text>", error=ScenarioError.at)
    return load_typed(data, Scenario, "<scenario text>", error=ScenarioError.at).check("<scenario text>")


def scenario_to_dict(s: Scenario) -> dict:
    """Plain-data form of a scenario (for summaries and fingerprints)."""
    return load_yaml(scenario_to_yaml(s), "<scenario text>", error=ScenarioError.at)
