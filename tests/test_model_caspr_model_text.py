"""The imported model's text: YAML that reloads to exactly the importer's data."""

import math

import yaml

from drake_cable.model.caspr.model_text import flow, model_text, scalar


def test_numbers_reload_exactly_even_in_exponent_form():
    for value in (0.1, 1e-05, 1.5e-07, 2.5e20, -3e-300, 1e16, 800000.0, 1 / 3, 0.0, -0.0, 7.0):
        assert yaml.safe_load(scalar(value)) == value
        assert isinstance(yaml.safe_load(scalar(value)), (int, float))
    assert yaml.safe_load(scalar(math.inf)) == math.inf and yaml.safe_load(scalar(-math.inf)) == -math.inf


def test_strings_that_yaml_would_misread_are_quoted():
    for text in ("yes", "no", "on", "null", "cable 1", "a: b", "#x", "-1", "1e3", "ünï", "[x]", "Upper Arm"):
        assert yaml.safe_load(scalar(text)) == text
    assert scalar("upper_arm") == "upper_arm"


def test_a_model_reloads_to_its_data_with_the_header_as_comments():
    data = {
        "name": "toy",
        "description": "CASPR model: toy, 'quoted'",
        "bodies": [
            {
                "name": "b",
                "mass": 1.25,
                "inertia": [1e-05, 0.1, 0.1, 0, 0, 0],
                "joint": {
                    "type": "revolute",
                    "parent": "world",
                    "axis": [1, 2, 2],
                    "actuated": True,
                    "q_min": [-math.inf],
                },
            }
        ],
        "cables": [
            {
                "name": "c",
                "f_max": math.inf,
                "route": [
                    {"pulley": {"point": [1, 2, 3], "axis": [0, 0, 1], "radius": 0.05}},
                    {"body": "b", "point": [0, 0, 0]},
                ],
            }
        ],
        "operational_space": {"type": "points", "points": [{"body": "b", "offset": [0, 0, 0], "axes": "xz"}]},
    }
    text = model_text(["first line", "  - a choice: yes"], data)
    assert text.startswith("# first line\n#   - a choice: yes\n")
    assert yaml.safe_load(text) == data
    assert flow([[0, 0.5], {"a": 1}]) == "[[0, 0.5], {a: 1}]"
