"""Generated corpora of bad command lines and corrupted ILC checkpoints (seeded), and how an
outcome is classified. Used by tests/test_cli.py, tests/test_learning_checkpoint.py and
scripts/robustness_table.py (which measures any drake-cable tree, e.g. an older commit).

Classification of one attempt (exit status, stderr, timed out?):
  hang        it did not end within the timeout;
  traceback   "Traceback (most recent call last)" on stderr, or an exception out of main();
  accepted    exit status 0 (every case here must be refused);
  clear       otherwise, when stderr holds one line ``drake-cable…: error: …`` and at most one
              more, ``hint: …``, the status is 2 and (for checkpoints) the message names the file
              and the checkpoint's bytes are unchanged;
  unclear     any other refusal (several lines, an internal error, no message, bytes changed).
"""

from __future__ import annotations

import json
import os
import random
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from tests.caspr_fixtures import link, op_set, position, write_model

REPO = Path(__file__).resolve().parents[1]

SEED = 13
#: Values no numeric option accepts.
GARBLED_NUMBERS = [
    "abc",
    "",
    "1e",
    "-1",
    "0",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "0x10",
    "1,5",
    "1/2",
    "true",
    "--",
]
#: Of those, the ones a pose (--q, any finite number) does not accept either.
GARBLED_REALS = ["abc", "", "1e", "nan", "inf", "-inf", "1e400", "0x10", "1,5", "1/2", "true"]


@dataclass
class Case:
    name: str
    argv: list[str]
    expect: str = "error"  # every case is a misuse
    files: dict = field(default_factory=dict)  # path -> bytes that must be unchanged afterwards


def prepare(tmp: Path) -> dict[str, Path]:
    """The files and folders the corpus refers to."""
    tmp.mkdir(parents=True, exist_ok=True)
    p = {
        "file": tmp / "a_file.txt",
        "empty_yaml": tmp / "empty.yaml",
        "binary_yaml": tmp / "binary.yaml",
        "list_yaml": tmp / "list.yaml",
        "foreign": tmp / "someones_folder",
        "ilc_folder": tmp / "an_ilc",
        "run_folder": tmp / "a_run",
        "empty_dir": tmp / "empty_dir",
        "out": tmp / "out",
        "caspr": tmp / "toy_caspr",
        "no_study": tmp / "no_cases.yaml",
        "mini_study": tmp / "mini_study.yaml",
    }
    p["file"].write_text("not a folder\n")
    p["empty_yaml"].write_text("")
    p["binary_yaml"].write_bytes(bytes(range(256)) * 4)
    p["list_yaml"].write_text("- 1\n- 2\n")
    p["foreign"].mkdir(exist_ok=True)
    (p["foreign"] / "thesis.tex").write_text("\\documentclass{article}\n")
    for folder, kind, name in (
        (p["ilc_folder"], "ilc", "checkpoint.json"),
        (p["run_folder"], "run", "summary.json"),
    ):
        folder.mkdir(exist_ok=True)
        (folder / name).write_text("{}\n")
        (folder / "manifest.json").write_text(json.dumps({"kind": kind, "files": {name: 3}, "sets": {}}))
    p["empty_dir"].mkdir(exist_ok=True)
    write_model(
        p["caspr"],
        [link(1, "S_EULER_XYZ", q_initial=[0.1, 0, 0])],
        op_sets=[op_set("tip", [position(1, (0, 0.3, 0))])],
        default_op_set="tip",
    )
    p["no_study"].write_text("name: nothing\ncases: []\n")
    table4 = yaml.safe_load((REPO / "diagrams" / "table4.yaml").read_text())
    table4["cases"] = [c for c in table4["cases"] if c["name"] == "fastkit_star"]
    table4.update(quick_duration=0.2, quick_iterations=1)
    p["mini_study"].write_text(yaml.safe_dump(table4, sort_keys=False))
    return p


def cli_misuses(tmp: Path) -> list[Case]:
    """At least 40 misuses of every subcommand (fixed ones, then garbled numbers drawn with SEED)."""
    p = prepare(tmp)
    out = str(p["out"])
    file = str(p["file"])
    short = ["--duration", "0.2", "--no-progress"]
    study = str(p["mini_study"])  # one case: an older drake-cable that accepts a misuse finishes soon
    quick = ["--iterations", "1", "--duration", "0.2", "--no-progress"]
    cases = [
        Case("no command", []),
        Case("unknown command", ["simulate", "bmarm_star"]),
        Case("compile: extra positional", ["compile", "bmarm_star"]),
        Case("compile: unknown option", ["compile", "--quick"]),
        Case("run: no scenario", ["run"]),
        Case("run: unknown scenario", ["run", "no_such_scenario"]),
        Case("run: missing file", ["run", "/nonexistent/x.yaml"]),
        Case("run: a folder as scenario", ["run", str(p["empty_dir"])]),
        Case("run: empty scenario file", ["run", str(p["empty_yaml"])]),
        Case("run: binary scenario file", ["run", str(p["binary_yaml"])]),
        Case("run: a list as scenario", ["run", str(p["list_yaml"])]),
        Case("run: extra positional", ["run", "bmarm_star", "bmarm_star"]),
        Case("run: unknown option", ["run", "bmarm_star", "--speed", "2"]),
        Case("run: option without value", ["run", "bmarm_star", "--duration"]),
        Case("run: --duration 1e300", ["run", "bmarm_star", "--duration", "1e300"]),
        Case("run: --out /proc/x", ["run", "bmarm_star", "--out", "/proc/x", *short]),
        Case("run: --out an existing file", ["run", "bmarm_star", "--out", file, *short]),
        Case("run: --out under a file", ["run", "bmarm_star", "--out", f"{file}/sub", *short]),
        Case("run: --out /dev/null", ["run", "bmarm_star", "--out", "/dev/null", *short]),
        Case("run: --out someone's folder", ["run", "bmarm_star", "--out", str(p["foreign"]), *short]),
        Case("run: --out an ILC's folder", ["run", "bmarm_star", "--out", str(p["ilc_folder"]), *short]),
        Case("run: --set without =", ["run", "bmarm_star", "--set", "theta.beta", *short]),
        Case("run: --set unknown key", ["run", "bmarm_star", "--set", "no.such.key=1", *short]),
        Case("run: --set broken YAML", ["run", "bmarm_star", "--set", "controller.kp=[[", *short]),
        Case("run: --emulate a simulation scenario", ["run", "bmarm_star", "--emulate", *short]),
        Case("run: --lockstep without --emulate", ["run", "bmarm_star", "--lockstep", *short]),
        Case("run: --serial-port and --emulate", ["run", "bmarm_helix_hardware", "--serial-port", "/dev/x", "--emulate"]),
        Case("run: missing serial device", ["run", "bmarm_helix_hardware", "--serial-port", "/dev/nonexistent", *short]),
        Case("run: --lockstep-clock alone", ["run", "bmarm_helix_hardware", "--lockstep-clock", "/tmp/no_socket"]),
        Case("describe: no robot", ["describe"]),
        Case("describe: unknown robot", ["describe", "no_such_robot"]),
        Case("describe: --q of the wrong size", ["describe", "bmarm", "--q", "1"]),
        Case("describe: --q not numbers", ["describe", "bmarm", "--q", "a", "b", "c", "d"]),
        Case("describe: a binary model", ["describe", str(p["binary_yaml"])]),
        Case("show: no --out", ["show", "bmarm"]),
        Case("show: --out /proc/x", ["show", "bmarm", "--out", "/proc/x"]),
        Case("show: --out a file", ["show", "bmarm", "--out", file]),
        Case("show: --q of the wrong size", ["show", "bmarm", "--q", "1", "2", "--out", out]),
        Case("study: no study", ["study"]),
        Case("study: no --out", ["study", study]),
        Case("study: unknown study", ["study", "no_such_study", "--out", out]),
        Case("study: empty study file", ["study", str(p["empty_yaml"]), "--out", out]),
        Case("study: a study without cases", ["study", str(p["no_study"]), "--out", out]),
        Case("study: --out /dev/null", ["study", study, "--quick", "--out", "/dev/null"]),
        Case("study: --out someone's folder", ["study", study, "--quick", "--out", str(p["foreign"])]),
        Case("study: --set broken", ["study", study, "--quick", "--out", out, "--set", "x"]),
        Case("study: --scheduler without dask", ["study", study, "--quick", "--out", out, "--scheduler", "tcp://127.0.0.1:1"]),
        Case("ilc: no scenario", ["ilc"]),
        Case("ilc: --resume without a checkpoint", ["ilc", "fastkit_helix", "--out", str(p["empty_dir"]), "--resume", *quick]),
        Case("ilc: --resume of a missing folder", ["ilc", "fastkit_helix", "--out", f"{out}/none", "--resume", *quick]),
        Case("ilc: unknown executor", ["ilc", "fastkit_helix", "--executor", "gpu", "--out", out, *quick]),
        Case("ilc: --out /proc/x", ["ilc", "fastkit_helix", "--out", "/proc/x", *quick]),
        Case("ilc: --out a run's folder", ["ilc", "fastkit_helix", "--out", str(p["run_folder"]), *quick]),
        Case("ilc: --scheduler without dask", ["ilc", "fastkit_helix", "--out", out, "--scheduler", "tcp://127.0.0.1:1", *quick]),
        Case("ilc: --iterations 100000", ["ilc", "fastkit_helix", "--out", out, "--iterations", "100000"]),
        Case("emulate: no scenario", ["emulate"]),
        Case("emulate: a simulation scenario", ["emulate", "bmarm_star", "--duration", "0.2"]),
        Case("emulate: unknown transport", ["emulate", "bmarm_helix_hardware", "--transport", "usb"]),
        Case("emulate: missing file", ["emulate", "/nonexistent/x.yaml"]),
        Case("try: no model", ["try"]),
        Case("try: no --out", ["try", "bmarm"]),
        Case("try: unknown model", ["try", "no_such_robot", "--out", out]),
        Case("try: extra positional", ["try", "bmarm", "spiderarm", "--out", out]),
        Case("try: unknown trajectory", ["try", "bmarm", "--trajectory", "square", "--out", out]),
        Case("try: --duration 1e300", ["try", "bmarm", "--duration", "1e300", "--out", out]),
        Case("try: --duration nan", ["try", "bmarm", "--duration", "nan", "--out", out]),
        Case("try: --duration -1", ["try", "bmarm", "--duration", "-1", "--out", out]),
        Case("try: --rate 0", ["try", "bmarm", "--rate", "0", "--out", out]),
        Case("try: --rate inf", ["try", "bmarm", "--rate", "inf", "--out", out]),
        Case("try: --out /proc/x", ["try", "bmarm", "--duration", "0.2", "--out", "/proc/x"]),
        Case("try: --out someone's folder", ["try", "bmarm", "--duration", "0.2", "--out", str(p["foreign"])]),
        Case("try: --out an ILC's folder", ["try", "bmarm", "--duration", "0.2", "--out", str(p["ilc_folder"])]),
        Case("try: a binary model", ["try", str(p["binary_yaml"]), "--out", out]),
        Case("bench: nothing", ["bench"]),
        Case("bench: unknown benchmark", ["bench", "gpu"]),
        Case("import: no source", ["import"]),
        Case("import: unknown source", ["import", "matlab", "x"]),
        Case("import caspr: no folder", ["import", "caspr"]),
        Case("import caspr: no --out", ["import", "caspr", str(p["caspr"])]),
        Case("import caspr: missing folder", ["import", "caspr", "/nonexistent", "--out", f"{out}/m.yaml"]),
        Case("import caspr: a file as folder", ["import", "caspr", file, "--out", f"{out}/m.yaml"]),
        Case("import caspr: an empty folder", ["import", "caspr", str(p["empty_dir"]), "--out", f"{out}/m.yaml"]),
        Case("import caspr: unknown cable set", ["import", "caspr", str(p["caspr"]), "--cable-set", "x", "--out", f"{out}/m.yaml"]),
        Case("import caspr: --out /proc/x.yaml", ["import", "caspr", str(p["caspr"]), "--out", "/proc/x.yaml"]),
        Case("import caspr: --out a folder", ["import", "caspr", str(p["caspr"]), "--out", str(p["empty_dir"])]),
        Case("import caspr: --out under a file", ["import", "caspr", str(p["caspr"]), "--out", f"{file}/m.yaml"]),
    ]  # fmt: skip
    rng = random.Random(SEED)
    numeric = [
        ("run --duration", ["run", "bmarm_star", "--no-progress", "--duration"]),
        (
            "ilc --duration",
            ["ilc", "fastkit_helix", "--out", out, "--iterations", "1", "--no-progress", "--duration"],
        ),
        (
            "ilc --iterations",
            ["ilc", "fastkit_helix", "--out", out, "--duration", "0.2", "--no-progress", "--iterations"],
        ),
        ("ilc --workers", ["ilc", "fastkit_helix", "--out", out, *quick, "--workers"]),
        ("study --workers", ["study", study, "--quick", "--out", out, "--no-progress", "--workers"]),
        ("emulate --duration", ["emulate", "bmarm_helix_hardware", "--duration"]),
        ("bench --repeats", ["bench", "model", "--repeats"]),
        ("bench --duration", ["bench", "controller", "--duration"]),
    ]
    always = {  # the issue's own examples, then three drawn
        "run --duration": ["inf", "nan", "-1"],
        "ilc --duration": ["-1"],
        "ilc --iterations": ["0"],
        "ilc --workers": ["0"],
        "study --workers": ["0"],
    }
    for label, argv in numeric:
        fixed = always.get(label, [])
        drawn = rng.sample([v for v in GARBLED_NUMBERS if v not in fixed], 3)
        for value in fixed + drawn:
            cases.append(Case(f"{label} {value!r}", [*argv, value]))
    for value in rng.sample(GARBLED_REALS, 3):
        cases.append(Case(f"describe --q {value!r}", ["describe", "fastkit_planar", "--q", value]))
    return cases


# ---------------------------------------------------------------------------------- checkpoints


def _edit(valid: bytes, change) -> bytes:
    data = json.loads(valid)
    change(data)
    return json.dumps(data).encode()


def _set(path: str, value):
    """A change setting the dotted ``path`` (list indices as numbers) to ``value``."""

    def change(data):
        keys = [int(k) if k.isdigit() else k for k in path.split(".")]
        target = data
        for key in keys[:-1]:
            target = target[key]
        target[keys[-1]] = value

    return change


def _drop(key: str):
    return lambda data: data.pop(key)


def checkpoint_corruptions(valid: bytes) -> list[tuple[str, bytes | str]]:
    """At least 30 corruptions of a valid checkpoint's bytes; ``str`` entries name a special
    file instead ("fifo", "folder", "sparse 1 GiB")."""
    rng = random.Random(SEED)
    data = json.loads(valid)
    nested = b"[" * 100_000 + b"]" * 100_000
    deep_summary = {"a": 1}
    for _ in range(40):
        deep_summary = {"a": deep_summary}
    cases: list[tuple[str, bytes | str]] = [
        ("empty", b""),
        ("blank", b"   \n\n"),
        ("truncated to 10 %", valid[: len(valid) // 10]),
        ("truncated to 50 %", valid[: len(valid) // 2]),
        ("truncated by one byte", valid[:-2]),
        ("random bytes", bytes(rng.randrange(256) for _ in range(2000))),
        ("random printable", "".join(rng.choice("{}[],:\"0123456789abc ") for _ in range(500)).encode()),
        ("[]", b"[]"),
        ("null", b"null"),
        ("a number", b"42"),
        ("a string", b'"checkpoint"'),
        ("{}", b"{}"),
        ("fingerprint only", json.dumps({"fingerprint": data["fingerprint"]}).encode()),
        ("no version", _edit(valid, _drop("version"))),
        ("version 1", _edit(valid, _set("version", 1))),
        ("version as text", _edit(valid, _set("version", "2"))),
        ("no records", _edit(valid, _drop("records"))),
        ("phases a string", _edit(valid, _set("phases", "main"))),
        ("unknown phase", _edit(valid, _set("phases", ["warmup", "main"]))),
        ("phase_index text", _edit(valid, _set("phase_index", "0"))),
        ("phase_index true", _edit(valid, _set("phase_index", True))),
        ("phase_index 1.5", _edit(valid, _set("phase_index", 1.5))),
        ("phase_index 99", _edit(valid, _set("phase_index", 99))),
        ("phase_index of 5000 digits", valid.replace(b'"phase_index": ', b'"phase_index": ' + b"9" * 5000 + b", \"x\": ", 1)),
        ("records an object", _edit(valid, _set("records", {}))),
        ("records of numbers", _edit(valid, _set("records", [1, 2]))),
        ("a record's theta text", _edit(valid, _set("records.0.theta", "0, 0"))),
        ("a record's success 'yes'", _edit(valid, _set("records.0.success", "yes"))),
        ("a record of a foreign robot", _edit(valid, _set("records.0.theta", [0.0] * 3))),
        ("a record's phase unknown", _edit(valid, _set("records.0.phase", "warmup"))),
        ("finished 'no'", _edit(valid, _set("finished", "no"))),
        ("finished in phase 0", _edit(valid, lambda d: d.update(finished=True, phase_index=0))),
        ("wall_time_s text", _edit(valid, _set("wall_time_s", "fast"))),
        ("wall_time_s NaN", _edit(valid, _set("wall_time_s", float("nan")))),
        ("wall_time_s negative", _edit(valid, _set("wall_time_s", -1.0))),
        ("history_rows disagree", _edit(valid, _set("history_rows", 999))),
        ("normalizer a list", _edit(valid, _set("normalizer", []))),
        ("normalizer mode unknown", _edit(valid, _set("normalizer.mode", "median"))),
        ("optimizer of another kind", _edit(valid, _set("optimizer", {"kind": "gradient_descent"}))),
        ("optimizer state incomplete", _edit(valid, _set("optimizer", {"kind": "particle_swarm"}))),
        ("pre_minima a list", _edit(valid, _set("pre_minima", [1]))),
        ("iterations of numbers", _edit(valid, _set("iterations", [1]))),
        ("an unknown field", _edit(valid, _set("colour", "blue"))),
        ("a duplicate key", valid.replace(b'"version": 2', b'"version": 2, "version": 2', 1)),
        ("another scenario's run", _edit(valid, lambda d: d.update(fingerprint="0123456789abcdef", scenario="other"))),
        ("nested 100 000 deep", nested),
        ("a record's summary nested 40 deep", _edit(valid, _set("records.0.summary", deep_summary))),
        ("latin-1 text", valid.replace(b'"scenario": "', "\"scenario\": \"é".encode("latin-1"), 1)),
        ("UTF-16", valid.decode().encode("utf-16")),
        ("UTF-8 with a BOM", b"\xef\xbb\xbf" + valid),
        ("fifo", "fifo"),
        ("folder", "folder"),
        ("sparse 1 GiB", "sparse 1 GiB"),
    ]  # fmt: skip
    return cases


def history_corruptions(history: bytes) -> list[tuple[str, bytes | str | None]]:
    """Changes of the history.csv beside a valid checkpoint, which must then disagree with it
    (None: the file removed; "folder": a folder in its place)."""
    lines = history.splitlines(keepends=True)
    assert len(lines) >= 3, "the history needs two rows"
    cells = lines[1].split(b",")
    cells[3] = b"0.5" if cells[3] != b"0.5" else b"0.25"  # P of the first rollout
    return [
        ("history.csv missing", None),
        ("history.csv empty", b""),
        ("history.csv truncated to 50 %", history[: len(history) // 2]),
        ("history.csv without its last row", b"".join(lines[:-1])),
        ("history.csv with a row more", history + lines[-1]),
        ("history.csv rows swapped", b"".join([lines[0], lines[2], lines[1], *lines[3:]])),
        ("history.csv a P edited", b"".join([lines[0], b",".join(cells), *lines[2:]])),
        ("history.csv a folder", "folder"),
    ]


def folder_corruptions(checkpoint: bytes, history: bytes) -> list[tuple[str, str, bytes | str | None]]:
    """(case, file name in the ILC folder, content): the checkpoint's corruptions, then the
    history's (:func:`checkpoint_corruptions`, :func:`history_corruptions`)."""
    return [(name, "checkpoint.json", c) for name, c in checkpoint_corruptions(checkpoint)] + [
        (name, "history.csv", c) for name, c in history_corruptions(history)
    ]


def write_corruption(path: Path, content: bytes | str | None) -> None:
    """Put one corruption at ``path`` (the checkpoint's or the history's place; None: none)."""
    if path.is_dir() and not path.is_symlink():
        path.rmdir()
    elif path.exists() or path.is_symlink():
        path.unlink()
    if content is None:
        return
    if content == "fifo":
        os.mkfifo(path)
    elif content == "folder":
        path.mkdir()
    elif content == "sparse 1 GiB":
        with open(path, "wb") as f:
            f.truncate(2**30)
    else:
        path.write_bytes(content)


def fingerprint_of(path: Path) -> bytes | str:
    """What a refusal must leave unchanged: the bytes (or the kind of special file)."""
    if not (path.exists() or path.is_symlink()):
        return "missing"
    if path.is_fifo():
        return "fifo"
    if path.is_dir():
        return "folder"
    if path.stat().st_size > 2**29:
        return f"sparse {path.stat().st_size}"
    return path.read_bytes()


def classify(code: int | None, stderr: str, *, timed_out: bool = False, names: str | None = None) -> str:
    """One attempt's class (see the module docstring); ``names``: text the error must contain."""
    if timed_out:
        return "hang"
    if "Traceback (most recent call last)" in stderr or code is None:
        return "traceback"
    if code == 0:
        return "accepted"
    lines = [line for line in stderr.splitlines() if line.strip()]
    if (
        code == 2
        and 1 <= len(lines) <= 2
        and lines[0].startswith("drake-cable")
        and ": error: " in lines[0]
        and (len(lines) == 1 or lines[1].startswith("hint: "))
        and (names is None or names in lines[0])
    ):
        return "clear"
    return "unclear"
