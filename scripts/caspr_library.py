"""Import every model of CASPR's public library and write the table docs/caspr_library.md.

    python scripts/caspr_library.py [--library DIR] [--out docs/caspr_library.md]
    python scripts/caspr_library.py --run [--only FOLDER ...] [--workers N]   # slow: the untuned runs

DIR is CASPR's ``data/model_config`` (its ``models/``, ``indev_models/``, ``test_models/``,
each with a ``*_list.csv`` of display name, folder, file names); the default is
``$DRAKE_CABLE_CASPR_LIBRARY/library`` with ``DRAKE_CABLE_CASPR_LIBRARY`` defaulting to
``/work/shared/reference/caspr_models``. Every listed model is imported with
:func:`drake_cable.model.caspr.import_caspr_folder` (default cable and operational sets), and
its row says whether it imported (or the refusal), what loaded (n, m, p, r) and whether the
start pose is statically feasible (tensions within bounds hold ``q_initial``:
``minimum_norm_actuation(robot, q_initial) is not None``).

Further columns are functions of the import: :func:`build_table` takes ``columns``, a mapping
of column title → ``f(report) -> str`` (``report`` an
:class:`~drake_cable.model.caspr.ImportReport`, ``None`` for a refused model); the default
fills "runs untuned" from ``docs/caspr_library_runs.json``.

**The untuned runs** (``--run``, slow: minutes per model on a busy machine): every imported model
runs ``drake-cable try FILE --duration 10`` (100 Hz, the generic settings, a helix or circle at
5 % of the estimated static (wrench-feasible) workspace, failing beyond 10 % of its size) in its own process; its outcome
(success or the failure and when, the position RMSE √(Σ RMSE_axis²), the max tracking error
against the goal, the tick's p50) is stored in ``docs/caspr_library_runs.json`` under the
model's folder, and the table is rewritten from it. ``--only`` reruns some models and keeps the
others' entries.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from drake_cable.errors import ModelError
from drake_cable.model.caspr import ImportReport, import_caspr_folder
from drake_cable.model.statics import minimum_norm_actuation

DEFAULT_REFERENCE = "/work/shared/reference/caspr_models"
LISTS = (("models", "public"), ("indev_models", "indev"), ("test_models", "test"))
REPO = Path(__file__).resolve().parents[1]
RUNS = REPO / "docs" / "caspr_library_runs.json"
RUN_DURATION = 10.0
RUN_TIMEOUT = 3600.0  # [s] one model's whole run, a guard against a hang

Column = Callable[[ImportReport | None], str]


def default_library() -> Path:
    """CASPR's model_config folder: ``$DRAKE_CABLE_CASPR_LIBRARY/library`` (see the module docstring)."""
    return Path(os.environ.get("DRAKE_CABLE_CASPR_LIBRARY", DEFAULT_REFERENCE)) / "library"


@dataclass
class Entry:
    """One line of a ``*_list.csv``: ``folder`` as listed, ``found`` where it is (or None)."""

    group: str
    name: str
    listed: str
    found: Path | None
    note: str = ""


@dataclass
class Row:
    entry: Entry
    report: ImportReport | None
    refusal: str
    static: bool | None


def library_entries(library: Path) -> list[Entry]:
    """Every model listed in the library's ``*_list.csv`` files, in list order; a folder missing
    as listed but present under another letter case is found there (and noted)."""
    entries = []
    for sub, group in LISTS:
        base = library / sub
        for lst in sorted(base.glob("*_list.csv")):
            with lst.open(newline="") as handle:
                for line in csv.reader(handle):
                    if not line or not line[0].strip():
                        continue
                    name, listed = line[0].strip(), line[1].strip().strip("/")
                    path = base / listed
                    entry = Entry(group, name, f"{sub}/{listed}", path if path.is_dir() else None)
                    if entry.found is None and path.parent.is_dir():
                        same = [p for p in path.parent.iterdir() if p.name.lower() == path.name.lower()]
                        if same:
                            entry.found = same[0]
                            entry.note = f"present as `{same[0].name}`: the list's letter case differs"
                    entries.append(entry)
    return entries


def refusal_kind(reason: str) -> str:
    """A short category of a refusal, for the counts."""
    kinds = (
        ("not an ideal cable", "non-ideal cables (spring, variable stiffness)"),
        ("screw_base_rotating_pulley", "screw_base_rotating_pulley winches"),
        (
            "mass matrix is not positive definite",
            "mass matrix singular at q_initial (Drake's forward dynamics fails)",
        ),
        ("principal moment", "inertia Drake rejects"),
        ("does not exist", "listed folder missing"),
    )
    return next((kind for key, kind in kinds if key in reason), "fault in the file")


def import_entry(entry: Entry, out_dir: Path) -> Row:
    if entry.found is None:
        return Row(entry, None, f"listed folder {entry.listed} does not exist", None)
    out = out_dir / (entry.listed.replace("/", "_") + ".yaml")
    try:
        report = import_caspr_folder(entry.found, out)
    except ModelError as exc:
        return Row(entry, None, str(exc), None)
    static = minimum_norm_actuation(report.robot, report.robot.q_initial) is not None
    return Row(entry, report, "", static)


def not_run_yet(report: ImportReport | None) -> str:
    return "not run yet" if report is not None else "—"


def run_key(report: ImportReport) -> str:
    """The key of a model in the runs file: its listed folder with ``/`` as ``_``."""
    return Path(report.out).stem


def load_runs(path: Path = RUNS) -> dict:
    """The stored untuned runs (empty if none)."""
    return json.loads(path.read_text()) if path.is_file() else {}


def describe_run(run: dict | None) -> str:
    """One cell of the "runs untuned" column."""
    if run is None:
        return "not run yet"
    if run.get("error"):
        return f"error: `{run['error']}`"
    p50 = f"tick p50 {run['tick_p50_ms']:.2f} ms" if run.get("tick_p50_ms") is not None else "no tick"
    if run["success"]:
        return (
            f"**tracks**: RMSE {run['rmse']:.3g} m, max {run['max_error']:.3g} m "
            f"(goal ≤ {run['goal']:.3g} m, {run['shape']} s = {run['size']:.3g} m), {p50}"
        )
    reason = run["failure_reason"].replace("|", "\\|").replace("\n", " ")
    if reason.startswith("infeasible start pose"):
        return "not run: **infeasible start pose** (no tensions hold q_initial)"
    errors = (
        f"; RMSE {run['rmse']:.3g} m, max {run['max_error']:.3g} m until then"
        if run.get("rmse") is not None
        else ""
    )
    return (
        f"**fails** at {run['failure_time']:.2f} s: {reason[:160]} ({run['shape']} s = {run['size']:.3g} m, "
        f"goal ≤ {run['goal']:.3g} m{errors}), {p50}"
    )


def runs_column(runs: dict) -> Column:
    return lambda report: "—" if report is None else describe_run(runs.get(run_key(report)))


def _summary_entry(summary: dict) -> dict:
    first = summary.get("first_run", {})
    rmse = summary.get("rmse")
    space = [v for k, v in (rmse or {}).items() if not k.startswith("rot_")]
    timing = summary.get("controller_time_ms") or {}
    return {
        "success": bool(summary["success"]),
        "failure_time": summary.get("failure_time"),
        "failure_reason": summary.get("failure_reason") or "",
        "rmse": float(sum(v * v for v in space) ** 0.5) if space else None,
        "max_error": summary.get("max_tracking_error"),
        "goal": first.get("tracking_goal"),
        "size": first.get("trajectory_size"),
        "shape": (summary.get("settings") or {}).get("trajectory", {}).get("shape", ""),
        "tick_p50_ms": timing.get("p50"),
        "ticks": summary.get("ticks"),
    }


def run_model(model_file: Path, out_dir: Path, duration: float = RUN_DURATION) -> dict:
    """One untuned run in its own process (``drake-cable try``); its summary's figures."""
    exe = str(Path(sys.executable).with_name("drake-cable"))
    cmd = [exe, "try", str(model_file), "--duration", str(duration), "--out", str(out_dir)]
    cmd += ["--no-animation", "--no-progress"]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=RUN_TIMEOUT)
    except subprocess.TimeoutExpired:
        return {"error": f"no result within {RUN_TIMEOUT:g} s"}
    summary = out_dir / "summary.json"
    if done.returncode not in (0, 1) or not summary.is_file():
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return {"error": f"exit code {done.returncode}: {last}"}
    return _summary_entry(json.loads(summary.read_text()))


def run_library(
    library: Path, only: list[str] | None = None, workers: int = 1, runs_path: Path = RUNS
) -> dict:
    """The untuned run of every imported model (or the ``only`` folders), stored in ``runs_path``."""
    runs = load_runs(runs_path)
    with tempfile.TemporaryDirectory() as tmp:
        rows = [import_entry(e, Path(tmp)) for e in library_entries(library)]
        todo = [
            r.report
            for r in rows
            if r.report is not None and (not only or r.entry.listed in only or run_key(r.report) in only)
        ]

        def one(report):
            key = run_key(report)
            entry = run_model(Path(report.out), Path(tmp) / "runs" / key)
            print(f"{key}: {describe_run(entry)}", flush=True)
            return key, entry

        with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
            for key, entry in pool.map(one, todo):
                runs[key] = entry
    runs_path.write_text(json.dumps(dict(sorted(runs.items())), indent=1) + "\n")
    return runs


def _relative(text: str, library: Path) -> str:
    return text.replace(str(library) + "/", "").replace("|", "\\|").replace("\n", " ")


def _run_counts(loaded: list, runs: dict) -> str:
    """ "; untuned: T track, F fail, I infeasible start" for the loaded rows with a stored run."""
    done = [runs[run_key(r.report)] for r in loaded if run_key(r.report) in runs]
    if not done:
        return ""
    infeasible = sum(1 for d in done if (d.get("failure_reason") or "").startswith("infeasible start pose"))
    tracks = sum(1 for d in done if d.get("success"))
    fail = len(done) - tracks - infeasible
    return f"; untuned: **{tracks} track**, {fail} fail, {infeasible} stop at the infeasible start"


def build_table(library: Path, columns: dict[str, Column] | None = None, out_dir: Path | None = None) -> str:
    """The markdown page: counts, then one row per listed model (module docstring)."""
    runs = load_runs() if columns is None else None
    columns = {"runs untuned": runs_column(runs)} if columns is None else columns
    with tempfile.TemporaryDirectory() as tmp:
        rows = [import_entry(e, out_dir or Path(tmp)) for e in library_entries(library)]
        extra = [[f(r.report) for f in columns.values()] for r in rows]
    lines = [
        "# CASPR's model library through `drake-cable import caspr`",
        "",
        "Generated by `python scripts/caspr_library.py` from CASPR's `data/model_config` (public",
        "repository, XML only, unmodified): every model of `models/`, `indev_models/` and",
        "`test_models/` as listed in their `*_list.csv`, imported with the default cable and",
        'operational sets. "loads" is the imported file loaded as a robot; "static" says whether',
        "tensions within the cable bounds (and free direct actuators) hold `q_initial` at rest.",
        "Refusals quote the importer's message (`FILE: ELEMENT: reason`, paths relative to the library).",
        "",
        '"runs untuned" is `drake-cable try FILE --duration 10` (`python scripts/caspr_library.py',
        "--run`, stored in `caspr_library_runs.json`): 100 Hz, bmarm_star's settings plus the",
        "null-space damping / posture term (its gains corrected for the modes that grow under held",
        "tensions where the start pose has a fast one: `held_modes`), a helix (or a circle) at 5 % of",
        "the estimated static (wrench-feasible) workspace (the box of the operational point over",
        "the seeded poses that tensions within bounds hold at rest);",
        "the run fails once the tracking error exceeds 10 % of the trajectory's size s, so **tracks**",
        "is the acceptance criterion (max error ≤ goal = 0.1 s). RMSE is of ‖e‖ over the position",
        "rows; tick p50 is the controller tick's median (wall clock, a busy 2-core machine).",
        "[choices.md](choices.md#a-first-run-on-any-model-drake-cable-try) says how the trajectory",
        "is chosen.",
        "",
        "## Counts",
        "",
    ]
    for _, group in LISTS:
        mine = [r for r in rows if r.entry.group == group]
        if not mine:
            continue
        present = sum(1 for r in mine if r.entry.found is not None and not r.entry.note)
        cased = sum(1 for r in mine if r.entry.note)
        loaded = [r for r in mine if r.report is not None]
        refused = Counter(refusal_kind(r.refusal) for r in mine if r.report is None)
        static = sum(1 for r in loaded if r.static)
        lines.append(
            f"* **{group}** ({len(mine)} listed; {present} present as listed"
            + (f", {cased} only under another letter case" if cased else "")
            + f"): **{len(loaded)} imported and loaded**, {len(mine) - len(loaded)} refused"
            + (" (" + "; ".join(f"{n} {k}" for k, n in refused.most_common()) + ")" if refused else "")
            + f"; start pose statically feasible for {static} of {len(loaded)}"
            + (_run_counts(loaded, runs) if runs is not None else "")
            + "."
        )
    total = [r for r in rows if r.report is not None]
    lines += [
        f"* all lists: {len(total)} of {len(rows)} imported and loaded, "
        f"{sum(1 for r in total if r.static)} with a statically feasible start pose.",
        "",
        "## Models",
        "",
        "| list | model | source folder | import | loads (n, m, p, r) | static at q_initial | "
        + " | ".join(columns)
        + " |",
        "|---|---|---|---|---|---|" + "---|" * len(columns),
    ]
    for row, cells in zip(rows, extra):
        e = row.entry
        folder = f"`{e.listed}`" + (f", {e.note}" if e.note else "")
        if row.report is None:
            status = f"refused: `{_relative(row.refusal, library)}`"
            loads, static = "—", "—"
        else:
            robot = row.report.robot
            sets = f"cable set `{row.report.cable_set}`, " + (
                f"op set `{row.report.operational_set}`"
                if row.report.operational_set
                else "op space by the importer's rule"
            )
            status = f"imported ({sets})"
            loads = f"yes ({robot.n}, {robot.m}, {robot.p}, {robot.r})"
            static = "yes" if row.static else "no"
        lines.append(
            f"| {e.group} | {e.name} | {folder} | {status} | {loads} | {static} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--library", type=Path, default=default_library(), help="CASPR's data/model_config folder"
    )
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "caspr_library.md")
    parser.add_argument(
        "--run", action="store_true", help="also run every imported model untuned (slow), into the runs file"
    )
    parser.add_argument("--only", nargs="+", help="with --run: only these folders (as listed, or run keys)")
    parser.add_argument("--workers", type=int, default=1, help="with --run: models run at the same time")
    args = parser.parse_args(argv)
    if not (args.library / "models").is_dir():
        print(
            f"caspr_library: no CASPR library at {args.library} (set DRAKE_CABLE_CASPR_LIBRARY)",
            file=sys.stderr,
        )
        return 2
    if args.run:
        run_library(args.library, args.only, args.workers)
    args.out.write_text(build_table(args.library))
    print(f"written: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
