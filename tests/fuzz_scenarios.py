"""Seeded generator of scenario-file, ``--set`` and study-file cases for the input fuzz corpus
(see ``tests/fuzz_inputs.py``): every setting of a full scenario given non-finite, huge,
mistyped and out-of-range values; robot-dependent sizes; YAML-level attacks; encodings; and
valid rewritings that must still load and run."""

from __future__ import annotations

import copy
import json
import random

import yaml

from tests.fuzz_inputs import (
    BIG_INT,
    DUP,
    REPO,
    Case,
    alias_bomb,
    dump,
    field_name,
    get_path,
    leaves,
    nested,
    numeric_leaves,
    set_path,
)
from tests.fuzz_models import replaced

SEED = 1313
FILE = "scenario.yaml"
BAD_NUMBERS = {
    "nan": ".nan",
    "inf": ".inf",
    "-inf": "-.inf",
    "1e300": "1.0e+300",
    "-1e300": "-1.0e+300",
    "bigint": BIG_INT,
    "overflow": "1.0e+400",
    "text": "abc",
    "list": "[1, [2]]",
    "mapping": "{a: 1}",
}
SIMULATION_BASES = (
    "bmarm_star",
    "spiderarm_rose",
    "fastkit_helix",
    "bmarm_star_twisted_avoid",
    "bmarm_helix_ilc",
)
#: Values that are bad for the setting, with the field the error must name (semantic ranges).
SEMANTIC = [
    (("duration",), 1e12),
    (("controller", "rate_hz"), 1e9),
    (("controller", "rate_hz"), -100),
    (("controller", "kp"), [-1.0]),
    (("controller", "kp"), [0.0]),
    (("controller", "kd"), [-1.0]),
    (("controller", "kp"), []),
    (("controller", "w_q"), [0.0]),
    (("controller", "manipulability", "k1"), -1.0),
    (("controller", "interference", "buffer"), -0.1),
    (("controller", "interference", "lambda_w"), 0.0),
    (("controller", "joint_limits", "hard_band"), -1.0),
    (("trajectory", "scale"), 0.0),
    (("trajectory", "amplitude"), -1.0),
    (("trajectory", "duration"), 0.0),
    (("trajectory", "duration"), 1e12),
    (("trajectory", "petals"), 0),
    (("trajectory", "petals"), 2.5),
    (("trajectory", "plane"), "xx"),
    (("trajectory", "vertices"), [[1.0]]),
    (("trajectory", "segment_durations"), [-1.0]),
    (("trajectory", "orientation", "axis"), [0, 0, 0]),
    (("theta", "beta"), -1.0),
    (("theta", "alpha"), 0.0),
    (("theta", "d"), [1e9]),
    (("ilc", "workers"), 0),
    (("ilc", "pattern_search", "iterations"), 0),
    (("ilc", "particle_swarm", "particles"), 0),
    (("ilc", "pre_iterations"), -1),
    (("ilc", "lower"), [10.0] * 6),  # above the default upper bounds
    (("simulation", "plant_time_step"), 0.005),
    (("simulation", "simulator", "max_step_size"), 0.005),
    (("simulation", "simulator", "use_error_control"), True),
    (("simulation", "simulator", "start_time"), 5.0),
    (("simulation", "simulator", "target_realtime_rate"), 1e-9),
    (("simulation", "simulator", "accuracy"), -1.0),
    (("simulation", "max_tracking_error"), 0.0),
    (("feedback", "length_noise"), -1.0),
    (("feedback", "seed"), -1),
    (("feedback", "fk_max_iterations"), 0),
    (("hardware", "connect_timeout"), 1e300),
    (("hardware", "baudrate"), 0),
    (("hardware", "watchdog_periods"), 0),
    (("hardware", "emulator", "drop_probability"), 2.0),
    (("hardware", "emulator", "cable_stiffness"), 1e300),
    (("mode",), "real"),
    (("controller", "solver"), "gurobi"),
    (("trajectory", "shape"), "spiral"),
    (("simulation", "simulator", "integration_scheme"), "rk4"),
    (("ilc", "executor"), "ray"),
    (("hardware", "transport"), "can"),
    (("controller", "manipulability", "enabled"), "maybe"),
    (("controller", "manipulability", "enabled"), 2),
]
#: Sizes that depend on the robot (BMArm: n = 4, r = 3), found when the robot is known.
ROBOT_SIZES = [
    (("theta", "d"), [0.0, 0.0], "theta.d"),
    (("q_initial",), [0.1, 0.0, 0.0], "q_initial"),
    (("controller", "kp"), [200.0, 200.0], "controller.kp"),
    (("controller", "w_q"), [1.0, 1.0], "controller.w_q"),
    (("controller", "w_a"), [1.0, 1.0], "controller.w_a"),
    (("ilc", "lower"), [-1.0, -1.0, -1.0], "ilc.lower"),
    (("controller", "joint_limits"), {"enabled": True, "coordinates": [99]}, "controller.joint_limits.coordinates"),
    (("controller", "interference"), {"enabled": True, "cable_bodies": ["nobody"]}, "controller.interference.cable_bodies"),
    (("controller", "interference"), {"enabled": True, "body_pairs": [["upper_arm", "nobody"]]}, "controller.interference.body_pairs"),
    (("robot",), "nosuch_robot", "robot"),
    (("robot",), "missing/model.yaml", "robot"),
]  # fmt: skip


def shipped(name: str) -> dict:
    return yaml.safe_load((REPO / "diagrams" / f"{name}.yaml").read_text())


def full(name: str) -> dict:
    """Every field of a shipped scenario, defaults included (what a user may set)."""
    from drake_cable.scenario import load_scenario, scenario_to_dict

    data = scenario_to_dict(load_scenario(name))
    data.pop("source", None)
    return json.loads(json.dumps(data))


def _case(name: str, text: str | bytes, field: str | None, expect: str = "error", files=None) -> Case:
    data = text.encode() if isinstance(text, str) else text
    return Case("scenario", name, {FILE: data, **(files or {})}, FILE, expect, field)


def number_cases(rng: random.Random) -> list[Case]:
    """Every number of a full BMArm scenario gets a bad value (kinds in turn), plus random ones
    in the other bases."""
    out = []
    data = full("bmarm_star")
    kinds = list(BAD_NUMBERS.items())
    for i, path in enumerate(numeric_leaves(data)):
        label, raw = kinds[i % len(kinds)]
        out.append(_case(f"number-{label}:bmarm_star:{path}", replaced(data, {path: raw}), field_name(path)))
    for base in SIMULATION_BASES[1:]:
        data = full(base)
        paths = numeric_leaves(data)
        for label, raw in rng.sample(kinds, 4):
            path = rng.choice(paths)
            out.append(_case(f"number-{label}:{base}:{path}", replaced(data, {path: raw}), field_name(path)))
    return out


def type_cases() -> list[Case]:
    out = []
    data = full("bmarm_star")
    for path in leaves(data):
        value = get_path(data, path)
        if isinstance(value, bool):
            for raw in ("2", "maybe", "yes"):
                out.append(_case(f"bool-{raw}:{path}", replaced(data, {path: raw}), field_name(path)))
        elif isinstance(value, str) and path != ("name",):
            out.append(_case(f"string-number:{path}", replaced(data, {path: "5"}), field_name(path)))
    for path in (("controller",), ("trajectory",), ("theta",), ("ilc", "pattern_search")):
        for label, raw in (("scalar", "5"), ("list", "[1, 2]"), ("text", "abc")):
            out.append(_case(f"section-{label}:{path}", replaced(data, {path: raw}), field_name(path)))
    for path, key in (((), "robots"), (("controller",), "kpp"), (("trajectory", "orientation"), "angle")):
        d = copy.deepcopy(data)
        (get_path(d, path) if path else d)[key] = 1
        out.append(_case(f"unknown-field:{field_name(path + (key,))}", dump(d), field_name(path + (key,))))
    return out


def semantic_cases() -> list[Case]:
    out = []
    for base in ("bmarm_star", "spiderarm_rose"):
        data = shipped(base)
        for path, value in SEMANTIC:
            d = copy.deepcopy(data)
            node = d
            for key in path[:-1]:
                node = node.setdefault(key, {})
            node[path[-1]] = value
            if path[-1] in ("amplitude", "petals"):
                d["trajectory"]["shape"] = "rose"
            if path == ("trajectory", "vertices"):
                d["trajectory"]["shape"] = "star"
            if path == ("ilc", "lower") and base == "spiderarm_rose":
                node[path[-1]] = [10.0] * 14
            out.append(_case(f"semantic:{base}:{field_name(path)}={value!r}", dump(d), field_name(path)))
    d = shipped("bmarm_star") | {"duration": 80_000.0}
    d["controller"]["rate_hz"] = 10_000
    out.append(_case("semantic-ticks:bmarm_star", dump(d), "duration"))
    for path, value, field in ROBOT_SIZES:
        d = copy.deepcopy(shipped("bmarm_star"))
        node = d
        for key in path[:-1]:
            node = node.setdefault(key, {})
        node[path[-1]] = value
        out.append(_case(f"robot-size:{field}={value!r}", dump(d), field))
    bad_model = b"name: broken\nbodies: []\n"
    d = shipped("bmarm_star") | {"robot": "broken.yaml"}
    out.append(Case("scenario", "robot-bad-model-file", {FILE: dump(d).encode(), "broken.yaml": bad_model}, FILE,
                    "error", "bodies", where="broken.yaml"))  # fmt: skip
    return out


def hostile_cases(rng: random.Random) -> list[Case]:
    out = []
    data = shipped("bmarm_star")
    anchors, alias = alias_bomb()
    for path in (("name",), ("robot",), ("controller", "kp"), ("trajectory", "shape"), ("theta",)):
        text = "_bomb: " + anchors + "\n" + replaced(data, {path: alias})
        out.append(_case(f"alias-bomb:{field_name(path)}", text, None))
    out.append(
        _case("alias-recursive:controller.kp", replaced(data, {("controller", "kp"): "&r [*r]"}), None)
    )
    for path in (("name",), ("controller", "kp"), ("trajectory",)):
        for depth, mapping in ((50_000, False), (50_000, True), (200, False)):
            kind = "map" if mapping else "seq"
            text = replaced(data, {path: nested(depth, mapping=mapping)})
            out.append(_case(f"deep-{kind}{depth}:{field_name(path)}", text, field_name(path)))
    out.append(_case("deep-document", nested(50_000), None))
    for where, key in (((), "robot"), (("controller",), "kp"), (("trajectory",), "duration"), (("theta",), "beta"),
                       (("controller", "manipulability"), "k1")):  # fmt: skip
        d = copy.deepcopy(data)
        mapping = get_path(d, where) if where else d
        mapping[DUP + key] = mapping[key]
        out.append(
            _case(
                f"duplicate-key:{field_name(where + (key,))}",
                dump(d).replace(DUP, ""),
                field_name(where + (key,)),
            )
        )
    for label, raw in (("python-object", "!!python/object/apply:os.system ['true']"), ("binary", "!!binary aGk="),
                       ("local-tag", "!Gaussian {mean: 1}"), ("timestamp", "2001-12-14")):  # fmt: skip
        out.append(
            _case(
                f"tag-{label}:controller.rate_hz",
                replaced(data, {("controller", "rate_hz"): raw}),
                "controller.rate_hz",
            )
        )
    text = dump(data)
    for codec in ("utf-16", "utf-16-le", "utf-32"):
        out.append(_case(f"encoding-{codec}", text.encode(codec), None))
    out.append(_case("encoding-latin-1", dump({**data, "name": "café"}).encode("latin-1"), None))
    raw = text.encode()
    out.append(_case("encoding-nul", raw[:40] + b"\x00" + raw[40:], None))
    out.append(_case("binary-random", bytes(rng.randrange(256) for _ in range(2048)), None))
    out.append(_case("size-3MiB", "#" * (3 << 20) + "\n" + text, None))
    for label, raw in (
        ("empty", ""),
        ("null", "null\n"),
        ("list", "[]\n"),
        ("number", "5\n"),
        ("text", "hello\n"),
    ):
        out.append(_case(f"top-{label}", raw, None))
    out.append(_case("two-documents", text + "---\n" + text, None))
    out.append(_case("truncated-in-list", text[: text.index("[") + 3], None))
    return out


def valid_cases() -> list[Case]:
    out = []
    for base in SIMULATION_BASES:
        text = (REPO / "diagrams" / f"{base}.yaml").read_text()
        out.append(_case(f"valid-as-is:{base}", text, None, "valid"))
    text = (REPO / "diagrams" / "bmarm_star.yaml").read_text()
    out += [
        _case("valid-crlf:bmarm_star", text.replace("\n", "\r\n"), None, "valid"),
        _case("valid-utf8-bom:bmarm_star", b"\xef\xbb\xbf" + text.encode(), None, "valid"),
        _case("valid-json:bmarm_star", json.dumps(shipped("bmarm_star")), None, "valid"),
        _case("valid-full:bmarm_star", dump(full("bmarm_star")), None, "valid"),
        _case(
            "valid-merge-key:bmarm_star",
            "_gains: &gains {kp: [200], kd: [28]}\n"
            + text.replace("controller:\n", "controller:\n  <<: *gains\n"),
            None,
            "valid",
        ),
        _case("valid-exponent:bmarm_star", text.replace("alpha: 1.0e-6", "alpha: 1e-6"), None, "valid"),
    ]
    return out


CSV = "samples.csv"
_GOOD_CSV = "t,x,y,z\n0,0,0,0\n0.5,0.001,0,0\n1,0,0,0\n"


def csv_cases(rng: random.Random) -> list[Case]:
    """``shape: csv`` with a bad samples file (named in the error, with the row where one is at
    fault), and a good one that runs."""
    data = shipped("bmarm_star")
    data["trajectory"] = {"shape": "csv", "file": CSV, "duration": 1.0}
    text = dump(data)
    bad = {
        "empty": (b"", None),
        "header-only": (b"t,x,y,z\n", None),
        "utf-16": (_GOOD_CSV.encode("utf-16"), None),
        "binary": (bytes(rng.randrange(256) for _ in range(2000)), None),
        "unknown-column": (_GOOD_CSV.replace("z", "w").encode(), "row 1"),
        "missing-column": (_GOOD_CSV.replace(",z", "").encode(), "row 1"),
        "nan": (_GOOD_CSV.replace("0.001", "nan").encode(), "row 3"),
        "inf": (_GOOD_CSV.replace("0.001", "inf").encode(), "row 3"),
        "text": (_GOOD_CSV.replace("0.001", "abc").encode(), "row 3"),
        "short-row": (_GOOD_CSV.replace("0.5,0.001,0,0", "0.5,0.001").encode(), "row 3"),
        "overflow": (_GOOD_CSV.replace("0.001", "1e400").encode(), "row 3"),
    }
    out = []
    for label, (csv_data, field) in bad.items():
        case = _case(f"csv-{label}:bmarm_star", text, field, files={CSV: csv_data})
        case.where = CSV
        out.append(case)
    missing = _case("csv-missing-file:bmarm_star", text, None)
    missing.where = CSV
    out.append(missing)
    out.append(_case("valid-csv:bmarm_star", text, None, "valid", files={CSV: _GOOD_CSV.encode()}))
    return out


def scenario_cases() -> list[Case]:
    rng = random.Random(SEED)
    cases = number_cases(rng) + type_cases() + semantic_cases() + hostile_cases(rng) + valid_cases()
    return cases + csv_cases(rng)


OVERRIDES_BAD = [
    "controller.kp=.nan", "controller.kp=[.inf]", "controller.rate_hz=1e9", "controller.rate_hz=-100",
    "controller.rate_hz=0", "duration=1e12", "duration=.inf", "duration=-1", "trajectory.scale=0",
    "trajectory.amplitude=-1", "trajectory.amplitude=.nan", "theta.beta=.inf", "theta.beta=-1", "theta.alpha=0",
    "controller.kd=[-28]", "controller.manipulability.k1=-1", "controller.interference.buffer=-0.1",
    "ilc.workers=0", "ilc.workers=1.5", "ilc.pattern_search.iterations=0", "feedback.seed=-1",
    "feedback.length_noise=1e300", "controller.kp=abc", "controller.kp={a: 1}", "controller=5", "controller=[1]",
    "trajectory.shape=spiral", "controller.solver=gurobi", "mode=real", "nokey=1", "controller.nokey=1",
    "controller.kp.x=1", "controller.kp=[1, 2]", "theta.d=[1, 2]", "q_initial=[0]",
    "controller.joint_limits={enabled: true, coordinates: [99]}", "robot=nosuch", "robot=/nonexistent/model.yaml",
    "simulation.simulator.max_step_size=0.005", "simulation.simulator.start_time=3",
    "simulation.simulator.target_realtime_rate=1e-9", "simulation.simulator.integration_scheme=rk4",
    "hardware.connect_timeout=1e300", "controller.manipulability.enabled=maybe",
    "controller.manipulability.enabled=yes", "trajectory.petals=2.5", "ilc.lower=[1, 2, 3]", "theta=5",
    "trajectory.duration=0", "controller.w_q=[1, 2]", f"controller.rate_hz={BIG_INT}", "controller.rate_hz=1.0e+400",
    "controller={kp: [1], kp: [2]}", "controller.kp=!!python/object/apply:os.system ['true']",
    "controller.kp=" + nested(50_000), "controller.kp=" + alias_bomb()[0], "duration=017",
]  # fmt: skip
OVERRIDES_MALFORMED = ["=5", "controller.kp", ".kp=1", "controller..kp=1", " =1"]
OVERRIDES_VALID = [
    "theta.beta=0.01", "controller.kp=[100]", "controller.avoidance_form=caspr", "duration=0.02",
    "theta.d=[0, 0, 0, 0]", "controller.manipulability.enabled=false", "controller.kd=[0]", "controller.rate_hz=200",
    "feedback.seed=3", "trajectory.shape=hold", "controller.kp=[150, 150, 150]", "theta={alpha: 1.0e-5, beta: 0.001}",
]  # fmt: skip


def override_cases() -> list[Case]:
    out = [
        Case("override", f"override-bad:{i}:{t[:60]}", {}, t, "error", None, "bmarm_star")
        for i, t in enumerate(OVERRIDES_BAD)
    ]
    out += [
        Case("override", f"override-malformed:{i}", {}, t, "error", None, "bmarm_star")
        for i, t in enumerate(OVERRIDES_MALFORMED)
    ]
    out += [
        Case("override", f"override-valid:{t}", {}, t, "valid", None, "bmarm_star") for t in OVERRIDES_VALID
    ]
    return out  # fmt: skip


def study_cases() -> list[Case]:
    base = yaml.safe_load((REPO / "diagrams" / "table4.yaml").read_text())
    name = "study.yaml"

    def case(label, text, field, expect="error"):
        data = text.encode() if isinstance(text, str) else text
        return Case("study", f"study-{label}", {name: data}, name, expect, field)

    def changed(path, value):
        d = copy.deepcopy(base)
        set_path(d, path, value)
        return dump(d)

    out = [
        case("valid", dump(base), None, "valid"),
        case("no-cases", changed(("cases",), []), "cases"),
        case("duplicate-case-name", changed(("cases", 1, "name"), base["cases"][0]["name"]), "cases"),
        case("unknown-scenario", changed(("cases", 0, "scenario"), "nosuch"), "cases[0].scenario"),
        case("trajectory-duration-nan", replaced(base, {("cases", 0, "trajectory", "duration"): ".nan"}), "cases[0].trajectory.duration"),
        case("trajectory-shape", changed(("cases", 0, "trajectory", "shape"), "spiral"), "cases[0].trajectory.shape"),
        case("ilc-iterations-zero", changed(("ilc_iterations",), 0), "ilc_iterations"),
        case("quick-iterations-zero", changed(("quick_iterations",), 0), "quick_iterations"),
        case("quick-duration-inf", replaced(base, {("quick_duration",): ".inf"}), "quick_duration"),
        case("feedback-noise-negative", changed(("feedback", "length_noise"), -1.0), "feedback.length_noise"),
        case("normalization", changed(("normalization",), "none"), "normalization"),
        case("beta-inf", replaced(base, {("cases", 3, "beta"): ".inf"}), "cases[3].beta"),
        case("q_initial-nan", replaced(base, {("cases", 0, "q_initial", 0): ".nan"}), "cases[0].q_initial"),
        case("unknown-field", changed(("casez",), []), "casez"),
        case("paper-text", changed(("cases", 0, "paper", "rmse_before"), "abc"), "cases[0].paper.rmse_before"),
        case("alias-bomb", "_b: " + alias_bomb()[0] + "\n" + dump(base), None),
        case("deep", replaced(base, {("name",): nested(50_000)}), "name"),
        case("utf-16", dump(base).encode("utf-16"), None),
        case("empty", "", None),
    ]  # fmt: skip
    d = copy.deepcopy(base)
    d["cases"][0][DUP + "name"] = "again"
    out.append(case("duplicate-key", dump(d).replace(DUP, ""), "cases[0].name"))
    return out
