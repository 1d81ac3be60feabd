"""Seeded generator of model-file cases for the input fuzz corpus (see ``tests/fuzz_inputs.py``):
every number of five base models replaced by non-finite, huge, overflowing and mistyped values;
alias bombs, deep nesting, duplicate keys, tags; other encodings and binary data; oversized
files; structural faults; degenerate cable geometry; and valid rewritings that must still load
and run."""

from __future__ import annotations

import copy
import gzip
import json
import math
import random

import yaml

from tests.fuzz_inputs import (
    BIG_INT,
    DUP,
    REPO,
    SENTINEL,
    Case,
    alias_bomb,
    dump,
    field_name,
    get_path,
    nested,
    numeric_leaves,
    set_path,
)

SEED = 13
FILE = "model.yaml"
#: Replacements of one number (raw YAML), each bad everywhere except where ``OPEN`` allows it.
BAD_NUMBERS = {
    "nan": ".nan",
    "inf": ".inf",
    "-inf": "-.inf",
    "1e308": "1.0e+308",
    "-1e308": "-1.0e+308",
    "1e300": "1.0e+300",
    "bigint": BIG_INT,
    "-bigint": "-" + BIG_INT,
    "overflow": "1.0e+400",
    "text": "abc",
    "list": "[1, 2]",
    "mapping": "{a: 1}",
    "bool": "true",
}
#: Fields where one infinity means "no bound".
OPEN = {"q_min": "-inf", "q_max": "inf", "f_max": "inf", "effort_min": "-inf", "effort_max": "inf"}


def bases() -> dict[str, dict]:
    paths = {
        "bmarm": REPO / "models/bmarm/bmarm.yaml",
        "spiderarm": REPO / "models/spiderarm/spiderarm.yaml",
        "fastkit": REPO / "models/fastkit_planar/fastkit_planar.yaml",
        "branching": REPO / "tests/models/branching.yaml",
        "acrobot": REPO / "models/acrobot_cables/acrobot_cables.yaml",
    }
    return {name: yaml.safe_load(p.read_text()) for name, p in paths.items()}


def _case(name: str, text: str | bytes, field: str | None, expect: str = "error", **kw) -> Case:
    data = text.encode() if isinstance(text, str) else text
    return Case("model", name, {FILE: data}, FILE, expect, field, **kw)


def replaced(data: dict, replacements: dict[tuple, str]) -> str:
    """``data`` dumped with the values at the paths replaced by raw YAML texts (in order)."""
    data = copy.deepcopy(data)
    for i, path in enumerate(replacements):
        set_path(data, path, f"{SENTINEL}{i}X")
    text = dump(data)
    for i, raw in enumerate(replacements.values()):
        assert f"{SENTINEL}{i}X" in text
        text = text.replace(f"{SENTINEL}{i}X", raw, 1)
    return text


def _first(data, first: str) -> dict:
    return {first: data.get(first, ""), **{k: v for k, v in data.items() if k != first}}


def number_cases(rng: random.Random, base: str, data: dict) -> list[Case]:
    out = []
    paths = numeric_leaves(data)
    for label, raw in BAD_NUMBERS.items():
        chosen = set()
        for _ in range(40):
            path = rng.choice(paths)
            name = next((k for k in reversed(path) if isinstance(k, str)), "")
            if OPEN.get(name) == label or path in chosen:
                continue
            chosen.add(path)
            if len(chosen) == 3:
                break
        for path in sorted(chosen, key=str):
            text = replaced(data, {path: raw})
            out.append(_case(f"number-{label}:{base}:{field_name(path)}:{path}", text, field_name(path)))
    return out


def hostile_yaml_cases(base: str, data: dict) -> list[Case]:
    out = []
    targets = [("name",), ("operational_space", "body"), ("cables", 0, "name"), ("cables", 0, "f_max")]
    targets += [("cables", 0, "route", 0)]
    if "bodies" in data:
        targets += [("bodies", 0, "mass"), ("bodies", 0, "joint", "parent"), ("bodies", 0, "com")]
    else:
        targets += [("multibody", "file")]
    anchors, alias = alias_bomb()
    for path in targets:
        text = replaced(_first(data, "description"), {("description",): anchors, path: alias})
        out.append(_case(f"alias-bomb:{base}:{field_name(path)}", text, None))
    # a small alias chain, used many times: the expansion, not one value, is too large
    small_anchor, small_alias = alias_bomb(levels=5, width=9)
    many = {("description",): small_anchor}
    for i in range(len(data["cables"])):
        many[("cables", i, "name")] = small_alias
    out.append(_case(f"alias-many:{base}", replaced(_first(data, "description"), many), None))
    out.append(_case(f"alias-recursive:{base}", replaced(data, {("name",): "&r [*r]"}), None))
    out.append(_case(f"alias-undefined:{base}", replaced(data, {("name",): "*nowhere"}), None))
    deep_targets = [("name",), ("cables", 0, "route"), ("operational_space", "offset")]
    deep_targets += [("bodies", 0, "mass"), ("bodies", 0, "joint", "location")] if "bodies" in data else []
    for path in deep_targets:
        for depth, mapping in ((50_000, False), (50_000, True), (200, False)):
            kind = "map" if mapping else "seq"
            text = replaced(data, {path: nested(depth, mapping=mapping)})
            out.append(_case(f"deep-{kind}{depth}:{base}:{field_name(path)}", text, field_name(path)))
    out.append(_case(f"deep-document:{base}", nested(50_000), None))
    # duplicate keys: the second one silently won before
    dups = [
        ((), "name"),
        (("operational_space",), "type"),
        (("cables", 0), "f_max"),
        (("cables", 0), "route"),
    ]
    if "bodies" in data:
        dups += [
            (("bodies", 0), "mass"),
            (("bodies", 0, "joint"), "type"),
            (("bodies", 1, "joint"), "parent"),
        ]
    for where, key in dups:
        d = copy.deepcopy(data)
        mapping = get_path(d, where) if where else d
        mapping[DUP + key] = mapping[key]
        text = dump(d).replace(DUP, "")
        out.append(
            _case(f"duplicate-key:{base}:{field_name(where + (key,))}", text, field_name(where + (key,)))
        )
    tags = {
        "python-object": "!!python/object/apply:os.system ['true']",
        "python-name": "!!python/name:os.system",
        "binary": "!!binary aGVsbG8=",
        "local-tag": "!custom 5",
        "set": "!!set {a, b}",
        "str-number": "!!str 5",
    }
    target = ("bodies", 0, "mass") if "bodies" in data else ("cables", 0, "f_max")
    for label, raw in tags.items():
        text = replaced(data, {target: raw})
        out.append(_case(f"tag-{label}:{base}:{field_name(target)}", text, field_name(target)))
    # a date is text in YAML 1.2 (a date object in YAML 1.1): a valid name
    out.append(
        _case(f"valid-date-like-name:{base}", replaced(data, {("name",): "2001-12-14"}), None, "valid")
    )
    text = dump(data)
    out.append(_case(f"two-documents:{base}", text + "---\n" + text, None))
    for label, raw in (
        ("empty", ""),
        ("comment-only", "# nothing\n"),
        ("null", "null\n"),
        ("list", "[1, 2]\n"),
    ):
        out.append(_case(f"top-{label}:{base}", raw, None))
    # numbers YAML 1.1 and 1.2 read differently (017: 15 or 17; 1:30: 90 or text)
    target = ("cables", 0, "f_max")
    for label, raw in (("octal", "017"), ("sexagesimal", "1:30")):
        out.append(_case(f"ambiguous-{label}:{base}", replaced(data, {target: raw}), field_name(target)))
    return out


def encoding_cases(rng: random.Random, base: str, data: dict) -> list[Case]:
    d = copy.deepcopy(data)
    d["description"] = "Café – “quoted” ≈ text"
    text = dump(d)
    out = []
    for label, codec in (("utf-16", "utf-16"), ("utf-16-le", "utf-16-le"), ("utf-16-be", "utf-16-be")):
        out.append(_case(f"encoding-{label}:{base}", text.encode(codec), None))
    out.append(_case(f"encoding-utf-32:{base}", text.encode("utf-32"), None))
    out.append(_case(f"encoding-latin-1:{base}", text.replace("–", "-").replace("“", '"').replace("”", '"')
                     .replace("≈", "~").encode("latin-1"), None))  # fmt: skip
    out.append(_case(f"encoding-cp1252:{base}", text.replace("≈", "~").encode("cp1252"), None))
    raw = text.encode()
    cut = raw.index("é".encode()) + 1
    out.append(_case(f"encoding-cut-multibyte:{base}", raw[:cut] + raw[cut + 1 :], None))
    out.append(_case(f"encoding-overlong:{base}", raw.replace(b"name:", b"n\xc1\xa1me:", 1), None))
    out.append(_case(f"encoding-surrogate:{base}", raw.replace("é".encode(), b"\xed\xa0\x80", 1), None))
    middle = len(raw) // 2
    out.append(_case(f"encoding-nul:{base}", raw[:middle] + b"\x00" + raw[middle:], None))
    out.append(_case(f"control-char:{base}", raw.replace(b"name: ", b"name: a\x07", 1), None))
    out.append(_case(f"binary-random:{base}", bytes(rng.randrange(256) for _ in range(4096)), None))
    out.append(_case(f"binary-gzip:{base}", gzip.compress(raw, mtime=0), None))
    out.append(
        _case(
            f"binary-png:{base}", b"\x89PNG\r\n\x1a\n" + bytes(rng.randrange(256) for _ in range(512)), None
        )
    )
    return out


def truncation_cases(rng: random.Random, base: str, data: dict) -> list[Case]:
    text = dump(data)
    out = []
    opens = [i for i, ch in enumerate(text) if ch == "["]
    for k, i in enumerate(sorted(rng.sample(opens, 3))):
        cut = i + 1 + rng.randrange(3)
        out.append(_case(f"truncated-in-list:{base}:{k}", text[:cut], None))
    at = text.index("operational_space:")
    out.append(_case(f"truncated-before-operational_space:{base}", text[:at], "operational_space"))
    quoted = dump(_first({**data, "description": "a quoted: description"}, "description"))
    cut = quoted.index("'a quoted") + 5
    out.append(_case(f"truncated-in-string:{base}", quoted[:cut], None))
    return out


def _drop(data, path):
    d = copy.deepcopy(data)
    parent = get_path(d, path[:-1]) if len(path) > 1 else d
    del parent[path[-1]]
    return d


def _with(data, path, value):
    d = copy.deepcopy(data)
    set_path(d, path, value)
    return d


def structure_cases(base: str, data: dict) -> list[Case]:
    """(data, field) faults of the structure and meaning of a model."""
    faults = [
        ("missing-name", _drop(data, ("name",)), "name"),
        ("missing-operational_space", _drop(data, ("operational_space",)), "operational_space"),
        ("unknown-top-field", {**data, "bodys": []}, "bodys"),
        ("name-empty", _with(data, ("name",), ""), "name"),
        ("name-number", _with(data, ("name",), 5), "name"),
        ("description-list", _with(data, ("description",), [1]), "description"),
        ("cable-name-control-character", _with(data, ("cables", 0, "name"), "c\nd"), "cables[0].name"),
        ("cables-mapping", _with(data, ("cables",), {"a": 1}), "cables"),
        ("cable-missing-f_max", _drop(data, ("cables", 0, "f_max")), "cables[0].f_max"),
        ("cable-f_min-negative", _with(data, ("cables", 0, "f_min"), -1.0), "cables[0].f_min"),
        ("cable-f_min-above-f_max", _with(data, ("cables", 0, "f_min"), 1e6), "cables[0].f_min"),
        ("cable-duplicate-name", _with(data, ("cables", 1, "name"), data["cables"][0]["name"]), "cables[1].name"),
        ("route-one-attachment", _with(data, ("cables", 0, "route"), data["cables"][0]["route"][:1]), "cables[0].route"),
        ("route-missing", _drop(data, ("cables", 0, "route")), "cables[0].route"),
        ("route-mapping", _with(data, ("cables", 0, "route"), {"world": [0, 0, 0]}), "cables[0].route"),
        ("attachment-empty", _with(data, ("cables", 0, "route", 0), {}), "cables[0].route[0]"),
        ("attachment-two-kinds", _with(data, ("cables", 0, "route", 1), {"world": [0, 0, 0], "body": "x", "point": [0, 0, 0]}), "cables[0].route[1]"),
        ("attachment-unknown-body", _with(data, ("cables", 0, "route", 1), {"body": "nobody", "point": [0, 0, 0]}), "cables[0].route[1].body"),
        ("attachment-pulley-not-first", _with(data, ("cables", 0, "route", 1), {"pulley": {"point": [0, 0, 1], "axis": [0, 0, 1], "radius": 0.05}}), "cables[0].route[1]"),
        ("operational-unknown-type", _with(data, ("operational_space", "type"), "velocity"), "operational_space.type"),
        ("operational-unknown-body", _with(data, ("operational_space",), {"type": "position", "body": "nobody"}), "operational_space.body"),
        ("operational-world", _with(data, ("operational_space",), {"type": "position", "body": "world"}), "operational_space.body"),
        ("operational-axes", _with(data, ("operational_space",), {**data["operational_space"], "axes": "xq"}), "operational_space.axes"),
    ]  # fmt: skip
    route = data["cables"][0]["route"]
    if "body" in route[-1]:
        twice = route + [copy.deepcopy(route[-1])]
        faults.append(
            ("route-repeated-attachment", _with(data, ("cables", 0, "route"), twice), "cables[0].route")
        )
    if "world" in route[0]:
        twice = [copy.deepcopy(route[0])] + route
        faults.append(
            ("route-repeated-world-point", _with(data, ("cables", 0, "route"), twice), "cables[0].route[1]")
        )
    if "bodies" in data:
        b0 = data["bodies"][0]
        faults += [
            ("missing-bodies", _drop(data, ("bodies",)), "bodies"),
            ("bodies-empty", _with(data, ("bodies",), []), "bodies"),
            ("bodies-text", _with(data, ("bodies",), "arm"), "bodies"),
            ("body-unknown-field", _with(data, ("bodies", 0, "masss"), 1.0), "bodies[0].masss"),
            ("body-named-world", _with(data, ("bodies", 0, "name"), "world"), "bodies[0].name"),
            ("body-duplicate-name", _with(data, ("bodies", 1, "name"), b0["name"]), "bodies[1].name"),
            ("body-missing-mass", _drop(data, ("bodies", 0, "mass")), "bodies[0].mass"),
            ("body-mass-negative", _with(data, ("bodies", 0, "mass"), -1.0), "bodies[0].mass"),
            ("body-missing-inertia", _drop(data, ("bodies", 0, "inertia")), "bodies[0].inertia"),
            ("inertia-short", _with(data, ("bodies", 0, "inertia"), [1, 2]), "bodies[0].inertia"),
            ("inertia-triangle", _with(data, ("bodies", 0, "inertia"), [0.01, 0.01, 0.05, 0, 0, 0]), "bodies[0].inertia"),
            ("inertia-negative", _with(data, ("bodies", 0, "inertia"), [-0.01, 0.01, 0.01, 0, 0, 0]), "bodies[0].inertia"),
            ("joint-missing", _drop(data, ("bodies", 0, "joint")), "bodies[0].joint"),
            ("joint-list", _with(data, ("bodies", 0, "joint"), []), "bodies[0].joint"),
            ("joint-unknown-field", _with(data, ("bodies", 0, "joint", "velocity"), 1), "bodies[0].joint.velocity"),
            ("joint-unknown-type", _with(data, ("bodies", 0, "joint", "type"), "revolute_w"), "bodies[0].joint.type"),
            ("joint-quaternion", _with(data, ("bodies", 0, "joint", "type"), "spherical_quaternion"), "bodies[0].joint.type"),
            ("joint-unknown-parent", _with(data, ("bodies", 0, "joint", "parent"), "nobody"), "bodies[0].joint.parent"),
            ("joint-cycle", _with(data, ("bodies", 0, "joint", "parent"), b0["name"]), "bodies[0].joint.parent"),
            ("joint-limits-crossed", _with(_with(data, ("bodies", 0, "joint", "q_min"), [1.0] * len(b0["joint"].get("q_initial", [0]))), ("bodies", 0, "joint", "q_max"), [-1.0] * len(b0["joint"].get("q_initial", [0]))), "bodies[0].joint.q_min"),
            ("joint-q_initial-length", _with(data, ("bodies", 0, "joint", "q_initial"), [0.0] * 7), "bodies[0].joint.q_initial"),
            ("joint-rotation-both", _with(data, ("bodies", 0, "joint", "rotation"), {"rpy": [0, 0, 0], "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}), "bodies[0].joint.rotation"),
            ("joint-rotation-not-orthonormal", _with(data, ("bodies", 0, "joint", "rotation"), {"matrix": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}), "bodies[0].joint.rotation.matrix"),
            ("joint-axis-zero", _with(_with(data, ("bodies", 0, "joint", "type"), "revolute"), ("bodies", 0, "joint", "axis"), [0, 0, 0]), "bodies[0].joint.axis"),
            ("joint-effort-unactuated", _with(_with(data, ("bodies", 0, "joint", "actuated"), False), ("bodies", 0, "joint", "effort_max"), [1.0] * len(b0["joint"].get("q_initial", [0]))), "bodies[0].joint.effort_max"),
            ("massless-chain", {**data, "bodies": [{**b, "mass": 0.0, "inertia": [0, 0, 0, 0, 0, 0]} for b in data["bodies"]]}, "bodies"),
            ("cables-empty-unactuated", _with(_with(data, ("cables",), []), ("bodies", 0, "joint", "actuated"), False), "cables"),
            ("many-bodies", {**data, "bodies": _chain(1500)}, "bodies"),
        ]  # fmt: skip
    else:
        faults += [
            ("multibody-missing-file", _drop(data, ("multibody", "file")), "multibody.file"),
            ("multibody-unknown-joint", _with(data, ("multibody", "joints", "wrist"), {"q_initial": [0]}), "multibody.joints.wrist"),
            ("multibody-with-bodies", {**data, "bodies": []}, "bodies"),
            ("multibody-downloaded", _with(data, ("multibody", "file"), "package://drake_models/x.urdf"), "multibody.file"),
            ("multibody-missing-package-file", _with(data, ("multibody", "file"), "package://drake/nothing/here.urdf"), "multibody.file"),
        ]  # fmt: skip
    faults.append(
        (
            "many-cables",
            {**data, "cables": [data["cables"][0] | {"name": f"c{i}"} for i in range(1200)]},
            "cables",
        )
    )
    long_route = (
        route[:1] + [copy.deepcopy(route[-1]) | {"point": [0.001 * i, 0, 0]} for i in range(1, 200)]
        if "body" in route[-1]
        else None
    )
    if long_route:
        faults.append(("long-route", _with(data, ("cables", 0, "route"), long_route), "cables[0].route"))
    return [_case(f"structure-{label}:{base}", dump(d), f) for label, d, f in faults]


def _chain(n: int) -> list[dict]:
    return [
        {
            "name": f"b{i}",
            "mass": 1.0,
            "inertia": [0.01, 0.01, 0.01, 0, 0, 0],
            "joint": {
                "type": "revolute_x",
                "parent": "world" if i == 0 else f"b{i - 1}",
                "location": [0, 0.1, 0],
            },
        }
        for i in range(n)
    ]


def size_cases(base: str, data: dict) -> list[Case]:
    text = dump(data)
    return [
        _case(f"size-comments-2MiB:{base}", "# padding " * 200_000 + "\n" + text, None),
        _case(f"size-description-2MiB:{base}", dump({**data, "description": "x" * (2 << 20)}), None),
        _case(f"size-20MiB:{base}", text + "#" * (20 << 20), None),
    ]


def valid_cases(base: str, data: dict) -> list[Case]:
    """Rewritings of a valid model that must still load and run."""
    text = dump(data)
    out = [
        _case(f"valid-as-is:{base}", text, None, "valid"),
        _case(
            f"valid-comments:{base}",
            "# a comment\n" + text.replace("\n", "  # trailing comment\n"),
            None,
            "valid",
        ),
        _case(f"valid-crlf:{base}", text.replace("\n", "\r\n"), None, "valid"),
        _case(f"valid-utf8-bom:{base}", b"\xef\xbb\xbf" + text.encode(), None, "valid"),
        _case(f"valid-document-markers:{base}", "---\n" + text + "...\n", None, "valid"),
        _case(f"valid-json:{base}", json.dumps(data, indent=1), None, "valid"),
        _case(
            f"valid-unicode-description:{base}", dump({**data, "description": "Café ≈ 1 m"}), None, "valid"
        ),
    ]
    d = copy.deepcopy(data)
    for cable in d["cables"]:
        cable["f_max"] = float("inf")
    out.append(_case(f"valid-unbounded-f_max:{base}", dump(d), None, "valid"))
    # anchors and aliases for a repeated value, and a merge key
    f_max = data["cables"][0]["f_max"]
    anchors = {("cables", 0, "f_max"): f"&fmax {f_max}"}
    for i in range(1, len(data["cables"])):
        if data["cables"][i]["f_max"] == f_max:
            anchors[("cables", i, "f_max")] = "*fmax"
    out.append(_case(f"valid-aliases:{base}", replaced(data, anchors), None, "valid"))
    merged = replaced(_first(data, "description"), {("description",): "&text 'a robot'"})
    out.append(_case(f"valid-alias-description:{base}", merged, None, "valid"))
    return out


def geometry_cases() -> list[Case]:
    """Degenerate cable geometry on a small arm, refused at load naming cable and attachments."""
    arm = {
        "name": "arm",
        "bodies": [
            {
                "name": "link",
                "mass": 1.0,
                "com": [0, 0.2, 0],
                "inertia": [0.01, 0.001, 0.01, 0, 0, 0],
                "joint": {"type": "revolute_x", "parent": "world", "q_initial": [0.1]},
            },
            {
                "name": "tip",
                "mass": 0.5,
                "com": [0, 0.1, 0],
                "inertia": [0.005, 0.0005, 0.005, 0, 0, 0],
                "joint": {
                    "type": "revolute_x",
                    "parent": "link",
                    "location": [0, 0.4, 0],
                    "q_initial": [0.2],
                },
            },
        ],
        "cables": [
            {
                "name": "up",
                "f_max": 100,
                "route": [{"world": [0, 0.3, 1]}, {"body": "link", "point": [0, 0.3, 0]}],
            },
            {
                "name": "down",
                "f_max": 100,
                "route": [{"world": [0, 0.3, -1]}, {"body": "link", "point": [0, 0.3, 0]}],
            },
            {
                "name": "tip_up",
                "f_max": 100,
                "route": [{"world": [0, 0.6, 1]}, {"body": "tip", "point": [0, 0.2, 0]}],
            },
            {
                "name": "tip_down",
                "f_max": 100,
                "route": [{"world": [0, 0.6, -1]}, {"body": "tip", "point": [0, 0.2, 0]}],
            },
        ],
        "operational_space": {"type": "position", "body": "tip", "offset": [0, 0.2, 0], "axes": "yz"},
    }
    pulley = {"pulley": {"point": [0, 0.3, 1], "axis": [0, 0, 1], "radius": 0.05}}
    cases = [
        ("same-body-point", ("cables", 0, "route"), [{"world": [0, 0.3, 1]}, {"body": "link", "point": [0, 0.3, 0]}, {"body": "link", "point": [0, 0.3, 0]}], "cables[0].route[2]"),
        ("same-world-point", ("cables", 0, "route"), [{"world": [0, 0.3, 1]}, {"world": [0, 0.3, 1]}, {"body": "link", "point": [0, 0.3, 0]}], "cables[0].route[1]"),
        # the tip's point at q_initial is the link's point: two bodies, one place
        ("bodies-meet", ("cables", 1, "route"), [{"world": [0, 0.3, -1]}, {"body": "link", "point": [0, 0.4, 0]}, {"body": "tip", "point": [0, 0, 0]}], "cables[1].route[2]"),
        ("world-point-on-body", ("cables", 0, "route"), [{"world": [0, 0.0, 0]}, {"body": "link", "point": [0, 0, 0]}], "cables[0].route[1]"),
        ("pulley-next-on-axis", ("cables", 0, "route"), [pulley, {"body": "link", "point": [0, 0.3, 0]}], None),
        ("pulley-at-body-point", ("cables", 0, "route"), [{"pulley": {"point": [0, 0.0, 0.0], "axis": [0, 0, 1], "radius": 0.05}}, {"body": "link", "point": [0, 0, 0]}], "cables[0].route[1]"),
        ("pulley-next-inside", ("cables", 0, "route"), [{"pulley": {"point": [0, 0, 0], "axis": [1, 0, 0], "radius": 0.5}}, {"body": "link", "point": [0, 0.2, 0]}], "cables[0].route[1]"),
        ("pulley-radius-zero", ("cables", 0, "route", 0), {"pulley": {"point": [0, 0.3, 1], "axis": [0, 0, 1], "radius": 0}}, "cables[0].route[0].pulley.radius"),
        ("pulley-axis-zero", ("cables", 0, "route", 0), {"pulley": {"point": [0, 0.3, 1], "axis": [0, 0, 0], "radius": 0.05}}, "cables[0].route[0].pulley.axis"),
        ("pulley-then-world", ("cables", 0, "route"), [pulley, {"world": [0, 0, 0]}, {"body": "link", "point": [0, 0.3, 0]}], "cables[0].route[1]"),
    ]  # fmt: skip
    out = [_case("geometry-valid-arm:arm", dump(arm), None, "valid")]
    for label, path, value, field in cases:
        data = _with(arm, path, value)
        if label == "pulley-next-on-axis":  # the next point straight below the pulley at q_initial
            q = 0.1
            y, z = 0.3 * math.cos(q), 0.3 * math.sin(q)
            data["cables"][0]["route"][0]["pulley"]["point"] = [0, y, z + 1]
            field = "cables[0].route[1]"
        out.append(_case(f"geometry-{label}:arm", dump(data), field))
    return out


def model_cases() -> list[Case]:
    rng = random.Random(SEED)
    out = []
    for base, data in bases().items():
        out += number_cases(rng, base, data)
        out += hostile_yaml_cases(base, data)
        out += encoding_cases(rng, base, data)
        out += truncation_cases(rng, base, data)
        out += structure_cases(base, data)
        out += valid_cases(base, data)
    out += size_cases("bmarm", bases()["bmarm"])
    out += geometry_cases()
    for case in out:  # no bounded actuation holds the branching test robot at rest (preflight)
        case.run = not case.name.endswith(":branching")
    return out
