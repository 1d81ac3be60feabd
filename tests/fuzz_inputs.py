"""The input fuzz corpus: seeded generators of bad (and some valid) model files, scenario files,
``--set`` values, study files, CASPR XML folders and URDF/SDFormat/MJCF files, and the verdict of
one case.

Each :class:`Case` is written into its own folder and fed to the public entry point a user
would hit (``load_robot``, ``load_scenario`` + ``build_closed_loop``, ``apply_overrides``,
``load_study`` + ``case_scenario``, ``import_caspr_folder``). Verdicts (:func:`verdict`):

* ``clear``: a bad case raised a :class:`~drake_cable.errors.DrakeCableError` whose message
  names the file (or the override) and the field, and is at most :data:`MAX_MESSAGE` long;
* ``unclear``: a DrakeCableError that misses the file or field, or is too long;
* ``traceback``: any other exception;
* ``accepted``: a bad case that loaded (wrongly accepted);
* ``ok`` / ``bad run``: a valid case loaded and ran a short run (``ok``), or did not;
* ``hang``: given by the measuring harness (``python -m tests.fuzz_inputs``) when a case does
  not finish within its generous per-case limit; the tests use one timeout for the whole corpus.

Re-measuring the issue's table (each case in a child process; a case over 30 s is a hang)::

    python -m tests.fuzz_inputs OUT.json [KIND,KIND...]   # measure, print the table
    python -m tests.fuzz_inputs --table OUT.json          # print the table of a measurement

The generators live in ``tests/fuzz_models.py``, ``tests/fuzz_scenarios.py`` and
``tests/fuzz_xml.py``; :func:`corpus` collects them. Only APIs that exist since the branch start
are used, so the same corpus measures the code before and after (the issue's table).
"""

from __future__ import annotations

import json
import os
import queue
import resource
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import yaml

#: Longest acceptable error message (a message quoting an expanded value is not clear).
MAX_MESSAGE = 2000
#: The short run of a valid case [s].
SHORT_RUN = 0.03
#: The sentinel a generator puts where a text-level replacement goes.
SENTINEL = "FUZZ_SENTINEL_VALUE"
DUP = "FUZZ_DUPLICATE__"
REPO = Path(__file__).resolve().parents[1]
#: libyaml's emitter where PyYAML has it (the pure-Python one costs ~20 s of CPU for the corpus).
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


@dataclass
class Case:
    """One input. ``files`` are written below the case folder; ``target`` is the file to load
    (relative) or, for ``override``, the ``KEY=VALUE`` text; ``field`` is what the error must
    name (None: the file alone); ``expect`` is ``error``, ``valid`` or ``run_failure``."""

    kind: str
    name: str
    files: dict[str, bytes]
    target: str
    expect: str = "error"
    field: str | None = None
    base: str = ""  # override: the base scenario
    label: str = ""  # the class of the case (for the table's footnotes)
    where: str = ""  # the file the error must name, if not ``target`` (a fault in another file)
    run: bool = True  # a valid case: also run briefly (False: a model no actuation holds at rest)

    def __post_init__(self):
        if not self.label:
            self.label = self.name.split(":")[0]


@dataclass
class Verdict:
    verdict: str
    detail: str = ""
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)


# ---------------------------------------------------------------- YAML text helpers


def dump(data) -> str:
    """Block YAML with flow-style leaves, keys in the given order."""
    return yaml.dump(
        data,
        Dumper=_DUMPER,
        sort_keys=False,
        default_flow_style=None,
        width=100_000,
        allow_unicode=True,
    )


def with_sentinel(data, path: tuple, replacement: str, *, value=SENTINEL) -> str:
    """``data`` dumped with the value at ``path`` replaced by the raw YAML ``replacement``."""
    copy = json.loads(json.dumps(data))
    set_path(copy, path, value)
    text = dump(copy)
    assert SENTINEL in text, path
    return text.replace(SENTINEL, replacement, 1)


def set_path(data, path: tuple, value) -> None:
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def get_path(data, path: tuple):
    node = data
    for key in path:
        node = node[key]
    return node


def field_name(path: tuple) -> str:
    """The loader's name of the field at ``path``: ``bodies[1].joint.location`` (indices into a
    vector of numbers dropped)."""
    path = list(path)
    while path and isinstance(path[-1], int):
        path.pop()
    out = ""
    for key in path:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else str(key))
    return out


def numeric_leaves(data, path=()) -> list[tuple]:
    """Paths of every number (not bool) in ``data``."""
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in numeric_leaves(v, path + (k,))]
    if isinstance(data, list):
        return [p for i, v in enumerate(data) for p in numeric_leaves(v, path + (i,))]
    if isinstance(data, (int, float)) and not isinstance(data, bool):
        return [path]
    return []


def leaves(data, path=()) -> list[tuple]:
    """Paths of every scalar in ``data``."""
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in leaves(v, path + (k,))]
    if isinstance(data, list):
        return [p for i, v in enumerate(data) for p in leaves(v, path + (i,))]
    return [path]


def alias_bomb(levels: int = 9, width: int = 9) -> tuple[str, str]:
    """(anchors to put in a flow list, the alias of the last level): ``width**levels`` elements."""
    parts = ["&a0 [" + ", ".join(["lol"] * width) + "]"]
    for i in range(1, levels):
        parts.append(f"&a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "[" + ", ".join(parts) + "]", f"*a{levels - 1}"


def nested(depth: int, *, mapping: bool = False) -> str:
    """A flow value nested ``depth`` levels deep."""
    if mapping:
        return "{a: " * depth + "1" + "}" * depth
    return "[" * depth + "1" + "]" * depth


BIG_INT = "9" * 400


# ---------------------------------------------------------------- verdicts


def _message_is_clear(case: Case, message: str, where: str) -> str | None:
    """None if ``message`` names ``where`` and the case's field, within MAX_MESSAGE; else why not."""
    if len(message) > MAX_MESSAGE:
        return f"message of {len(message)} characters"
    if where not in message:
        return f"message does not name {where!r}"
    if case.field is not None and case.field not in message:
        return f"message does not name the field {case.field!r}"
    return None


def hold_scenario(robot: str) -> dict:
    """A short hold run of any robot (valid model cases)."""
    return {
        "name": "fuzz_hold",
        "robot": robot,
        "trajectory": {"shape": "hold", "duration": SHORT_RUN},
        "controller": {"rate_hz": 100, "kp": [200], "kd": [28]},
    }


def _short_run(scenario) -> tuple[bool, str]:
    """Run ``scenario`` for SHORT_RUN s; (ran without a crash, summary outcome)."""
    from drake_cable.closed_loop import build_closed_loop
    from drake_cable.run_loop import simulate

    scenario.duration = min(SHORT_RUN, scenario.run_duration())
    built = build_closed_loop(scenario)
    try:
        result = simulate(built)
    finally:
        built.close()
    summary = result.summary
    return bool(summary["success"]), str(summary.get("failure_reason"))


def _act(case: Case, root: Path):
    """Do what a user does with the case; returns (what the error must name, a run callback)."""
    from drake_cable.model.robot import load_robot
    from drake_cable.scenario import apply_overrides, load_scenario, parse_scenario

    if case.kind in ("model", "multibody"):
        path = root / case.target
        load_robot(path)
        return str(path), lambda: _short_run(parse_scenario(dump(hold_scenario(str(path))), "hold.yaml"))
    if case.kind == "scenario":
        from drake_cable.closed_loop import build_closed_loop

        path = root / case.target
        scenario = load_scenario(path)
        build_closed_loop(scenario).close()
        return str(path), lambda: _short_run(scenario)
    if case.kind == "override":
        from drake_cable.closed_loop import build_closed_loop

        scenario = apply_overrides(load_scenario(case.base), [case.target])
        build_closed_loop(scenario).close()
        return case.target.partition("=")[0].strip() or case.target, lambda: _short_run(scenario)
    if case.kind == "study":
        from drake_cable.study import case_scenario, load_study

        path = root / case.target
        study = load_study(path)
        for c in study.cases:
            case_scenario(study, c, quick=True)
        return str(path), None
    if case.kind == "caspr":
        from drake_cable.model.caspr import import_caspr_folder

        folder = root / case.target
        out = root / "imported.yaml"
        import_caspr_folder(folder, out)
        return str(folder), lambda: _short_run(parse_scenario(dump(hold_scenario(str(out))), "hold.yaml"))
    raise ValueError(case.kind)


def _where(case: Case, root: Path) -> str:
    """What a clear message must name: the file (or folder), or the override's key."""
    if case.kind == "override":
        return case.target.partition("=")[0].strip() or "override"
    return str(root / (case.where or case.target))


def verdict(case: Case, root: Path) -> Verdict:
    """Write the case below ``root`` and judge it (module docstring)."""
    from drake_cable.errors import DrakeCableError

    root.mkdir(parents=True, exist_ok=True)
    for rel, data in case.files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
    t0 = time.perf_counter()
    try:
        _, run = _act(case, root)
    except DrakeCableError as exc:
        message = str(exc)
        elapsed = time.perf_counter() - t0
        if case.expect != "error":
            return Verdict("bad run", f"valid case refused: {message[:300]}", elapsed)
        why = _message_is_clear(case, message, _where(case, root))
        if why is None:
            return Verdict("clear", message[:300], elapsed)
        return Verdict("unclear", f"{why}: {message[:300]}", elapsed)
    except BaseException as exc:  # noqa: BLE001 - the verdict of any other exception
        if isinstance(exc, KeyboardInterrupt):
            raise
        lines = traceback.format_exception_only(type(exc), exc)
        return Verdict("traceback", "".join(lines)[:300], time.perf_counter() - t0)
    if case.expect == "error":
        return Verdict("accepted", "loaded without an error", time.perf_counter() - t0)
    if run is None or not case.run:
        return Verdict("ok", "loaded", time.perf_counter() - t0)
    try:
        success, reason = run()
    except BaseException as exc:  # noqa: BLE001
        if isinstance(exc, KeyboardInterrupt):
            raise
        text = "".join(traceback.format_exception_only(type(exc), exc))
        return Verdict("bad run", f"the short run raised {text[:300]}", time.perf_counter() - t0)
    elapsed = time.perf_counter() - t0
    if case.expect == "valid":
        return Verdict("ok" if success else "bad run", reason, elapsed)
    named = not success and reason not in ("None", "") and "Error" not in reason and "nan" not in reason
    return Verdict("ok" if named else "bad run", reason, elapsed)


GOOD = {"clear", "ok"}
#: The one timeout of the corpus tests [s]: generous (the whole corpus takes ~15 s of CPU here);
#: it only turns a hang into a failure (the worker process is stopped with a traceback dump).
CORPUS_TIMEOUT = 900
CHUNK = 40


def chunks(kinds: tuple[str, ...]) -> list[tuple[str, int]]:
    """``(kinds, chunk index)`` parameters of the corpus tests (cases in order, CHUNK each)."""
    n = sum(1 for c in corpus_cached() if c.kind in kinds)
    return [(",".join(kinds), i) for i in range((n + CHUNK - 1) // CHUNK)]


_CORPUS: list[Case] | None = None


def corpus_cached() -> list[Case]:
    global _CORPUS
    if _CORPUS is None:
        _CORPUS = corpus()
    return _CORPUS


def judge_chunk(kinds: str, index: int, root: Path) -> list[str]:
    """The cases of one chunk that are not good, as lines ``name: verdict: detail``."""
    cases = [c for c in corpus_cached() if c.kind in kinds.split(",")][index * CHUNK : (index + 1) * CHUNK]
    bad = []
    for i, case in enumerate(cases):
        v = verdict(case, root / f"case{i}")
        if v.verdict not in GOOD:
            bad.append(f"{case.name}: {v.verdict}: {v.detail}")
    return bad


def corpus() -> list[Case]:
    """Every case of the corpus, in a fixed order (seeded generators)."""
    from tests.fuzz_models import model_cases
    from tests.fuzz_scenarios import override_cases, scenario_cases, study_cases
    from tests.fuzz_xml import caspr_cases, multibody_cases

    cases = model_cases() + multibody_cases() + caspr_cases()
    cases += scenario_cases() + override_cases() + study_cases()
    names = [c.name for c in cases]
    assert len(set(names)) == len(names), "case names must be unique"
    return cases


# ---------------------------------------------------------------- the measuring harness

ROWS = {
    "model": "model files (`load_robot`)",
    "multibody": "URDF/SDFormat/MJCF files (`multibody:`)",
    "caspr": "CASPR XML folders (`import caspr`)",
    "scenario": "scenario files (`run FILE`)",
    "override": "`--set` overrides",
    "study": "study files (`study FILE`)",
}


def _worker(indices: list[int], root: str) -> None:
    """Child process: judge the cases, one JSON line each on stdout."""
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
    sys.setrecursionlimit(10_000)
    cases = corpus()
    for i in indices:
        print(json.dumps({"start": i}), flush=True)
        v = verdict(cases[i], Path(root) / f"case{i}")
        print(
            json.dumps({"index": i, "verdict": v.verdict, "detail": v.detail, "seconds": v.seconds}),
            flush=True,
        )


def measure(out: Path, per_case_limit: float = 30.0, kinds: set[str] | None = None) -> dict:
    """Judge every case in child processes; a case that takes longer than ``per_case_limit`` s
    is a ``hang`` (its process is killed and the next one continues)."""
    import tempfile

    cases = corpus()
    todo = [i for i, c in enumerate(cases) if kinds is None or c.kind in kinds]
    results: dict[int, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        while todo:
            cmd = [sys.executable, "-m", "tests.fuzz_inputs", "--worker", tmp, ",".join(map(str, todo))]
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, cwd=os.getcwd())
            lines: queue.Queue = queue.Queue()
            threading.Thread(
                target=lambda: [lines.put(x) for x in proc.stdout] + [lines.put(None)], daemon=True
            ).start()
            current, started = None, time.monotonic()
            while True:
                try:
                    line = lines.get(timeout=0.5)
                except queue.Empty:
                    line = ""
                if line is None:
                    break
                if line:
                    msg = json.loads(line)
                    if "start" in msg:
                        current, started = msg["start"], time.monotonic()
                    else:
                        results[msg["index"]] = msg
                        current = None
                if current is not None and time.monotonic() - started > per_case_limit:
                    proc.kill()
                    results[current] = {
                        "index": current,
                        "verdict": "hang",
                        "detail": f"> {per_case_limit} s",
                    }
                    break
            proc.wait()
            if current is not None and current not in results:  # the worker died on this case
                results[current] = {"index": current, "verdict": "traceback", "detail": "process died"}
            todo = [i for i in todo if i not in results]
    table = {}
    for i, r in results.items():
        c = cases[i]
        row = table.setdefault(c.kind, {})
        row[r["verdict"]] = row.get(r["verdict"], 0) + 1
        r.update(kind=c.kind, name=c.name, expect=c.expect, label=c.label)
    out.write_text(json.dumps({"table": table, "cases": [results[i] for i in sorted(results)]}, indent=1))
    return table


def print_table(table: dict) -> None:
    """The issue's table (bad inputs: tried, clear error, unclear error, raw traceback, hang,
    wrongly accepted) and the valid inputs of the corpus (tried, loaded and ran, refused or
    failed)."""
    bad = ["clear", "unclear", "traceback", "hang", "accepted"]
    print(
        "| path | bad tried | clear error | unclear error | raw traceback | hang | wrongly accepted "
        "| valid tried | valid ok | valid refused or failed |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for kind, label in ROWS.items():
        row = table.get(kind, {})
        n_bad = sum(row.get(c, 0) for c in bad)
        n_valid = row.get("ok", 0) + row.get("bad run", 0)
        cells = [n_bad, *(row.get(c, 0) for c in bad), n_valid, row.get("ok", 0), row.get("bad run", 0)]
        print(f"| {label} | " + " | ".join(map(str, cells)) + " |")


if __name__ == "__main__":
    if sys.argv[1] == "--worker":
        _worker([int(x) for x in sys.argv[3].split(",")], sys.argv[2])
    elif sys.argv[1] == "--table":  # the table of an earlier measurement
        print_table(json.loads(Path(sys.argv[2]).read_text())["table"])
    else:
        kinds = set(sys.argv[2].split(",")) if len(sys.argv) > 2 else None
        print_table(measure(Path(sys.argv[1]), kinds=kinds))
