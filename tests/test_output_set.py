"""Output sets (drake_cable.output_set): a set replaces its folder as a whole; a failure keeps
the old set and leaves no temporary folder; a killed writer's leftovers are tidied by the next
one; foreign folders are refused. Then the commands: ``run``, ``ilc`` and ``study`` killed after
every write and rename step (tests/kill_harness.py) and under a file-size limit always leave a
complete, self-consistent set, old or new."""

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drake_cable import output_set
from drake_cable.cli import main
from drake_cable.errors import OutputError
from drake_cable.learning.checkpoint import read_checkpoint
from drake_cable.learning.report import history_csv
from drake_cable.output_set import MANIFEST, OutputSet, prepare_folder, set_problems

REPO = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, LCM_DEFAULT_URL="memq://", MPLBACKEND="Agg")


def write_set(out: Path, files: dict, kind: str = "run", **kwargs) -> Path:
    with OutputSet(out, kind, **kwargs) as s:
        for name, text in files.items():
            (s.path / name).parent.mkdir(parents=True, exist_ok=True)
            (s.path / name).write_text(text)
    return s.out


def contents(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def beside(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name != out.name)


# ---------------------------------------------------------------------------------- the mechanism


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "two_renames"])
def test_a_set_replaces_the_folder_as_a_whole(tmp_path, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr(output_set, "_exchange", lambda a, b: False)
    out = tmp_path / "out"
    write_set(out, {"a.txt": "old a", "b.txt": "old b"})
    write_set(out, {"a.txt": "new a", "c/d.txt": "new d"})
    assert contents(out) == {"a.txt": b"new a", "c/d.txt": b"new d", MANIFEST: (out / MANIFEST).read_bytes()}
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["kind"] == "run" and manifest["files"] == {"a.txt": 5, "c/d.txt": 5}
    assert set_problems(out, "run") == [] and beside(out) == []


def test_a_failure_inside_the_block_keeps_the_old_set_and_removes_the_temporary_folder(tmp_path):
    out = write_set(tmp_path / "out", {"a.txt": "old"})
    before = contents(out)
    with pytest.raises(RuntimeError, match="boom"), OutputSet(out, "run") as s:
        (s.path / "a.txt").write_text("half")
        raise RuntimeError("boom")
    assert contents(out) == before and beside(out) == []


def test_a_write_error_becomes_one_output_error_naming_the_folder_and_the_file(tmp_path):
    out = write_set(tmp_path / "out", {"a.txt": "old"})
    before = contents(out)
    with pytest.raises(OutputError) as info, OutputSet(out, "run") as s:
        raise OSError(27, "File too large", str(s.path / "trace.npz"))
    message = str(info.value)
    assert str(out) in message and "File too large" in message and "trace.npz" in message
    assert "previous outputs" in message and "\n" not in message
    assert contents(out) == before and beside(out) == []


def test_a_killed_writers_leftovers_are_tidied_and_a_lost_old_set_is_put_back(tmp_path):
    out = write_set(tmp_path / "out", {"a.txt": "old"})
    dead = 2**22 + 12345  # above pid_max's default: no such process
    (tmp_path / f".out.tmp-{dead}-0123abcd").mkdir()
    prepare_folder(out, "run")
    assert beside(out) == []
    # a two-rename swap killed between its renames: no out, the old set beside it
    old = tmp_path / f".out.old-{dead}-89abcdef"
    out.rename(old)
    (tmp_path / f".out.tmp-{dead}-0123abcd").mkdir()
    prepare_folder(out, "run")
    assert (out / "a.txt").read_text() == "old" and beside(out) == []


def test_a_live_writers_temporary_folder_is_left_alone(tmp_path):
    out = write_set(tmp_path / "out", {"a.txt": "old"})
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_path / f".out.tmp-{child.pid}-0123abcd"
        live.mkdir()
        write_set(out, {"a.txt": "new"})
        assert live.exists()
    finally:
        child.kill()
        child.wait()


def test_foreign_folders_and_other_kinds_are_refused_before_anything_is_written(tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("mine")
    with pytest.raises(OutputError, match="thesis.tex") as info:
        prepare_folder(home, "run")
    assert "empty or new folder" in info.value.hint
    run = write_set(tmp_path / "run", {"summary.json": "{}"})
    with pytest.raises(OutputError, match="outputs of a run, not of an ILC"):
        prepare_folder(run, "ilc")
    legacy = tmp_path / "legacy"  # an older drake-cable's run folder (no manifest)
    legacy.mkdir()
    (legacy / "summary.json").write_text("{}")
    prepare_folder(legacy, "run", lambda p: p.name == "summary.json")
    assert (home / "thesis.tex").read_text() == "mine"


def test_the_current_folder_and_its_parents_are_refused(tmp_path, monkeypatch):
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    for where in (".", str(here), str(tmp_path), "sub/.."):
        with pytest.raises(OutputError, match="is the current folder or holds it"):
            prepare_folder(where, "run")
    assert prepare_folder("sub", "run") == here / "sub"  # a folder inside is fine (absolute)


@pytest.mark.parametrize(
    "where, reason",
    [
        ("/proc/x", "cannot create files in /proc"),
        ("FILE", "exists and is not a folder"),
        ("FILE/sub", "exists and is not a folder"),
        ("FILE/a/b", "FILE is not a folder"),
        ("/dev/null", "exists and is not a folder"),
    ],
)
def test_unusable_output_folders_are_refused_in_one_line(tmp_path, where, reason):
    (tmp_path / "FILE").write_text("x")
    path = where.replace("FILE", str(tmp_path / "FILE"))
    with pytest.raises(OutputError, match=reason.replace("FILE", str(tmp_path / "FILE"))) as info:
        prepare_folder(path, "run")
    assert path.split("/")[1] in str(info.value) and "\n" not in str(info.value)


def test_carried_entries_are_shared_not_rewritten_and_nested_sets_are_checked(tmp_path):
    study = write_set(tmp_path / "study", {"table.md": "one"}, "study")
    write_set(study / "case_a", {"checkpoint.json": "{}"}, "ilc")
    write_set(study, {"table.md": "two"}, "study", carry=["case_a"])
    assert (study / "case_a" / "checkpoint.json").read_text() == "{}"
    assert json.loads((study / MANIFEST).read_text())["sets"] == {"case_a": "ilc"}
    assert set_problems(study, "study") == []
    (study / "case_a" / "checkpoint.json").write_text("{} ")
    assert any("checkpoint.json has 3 bytes" in p for p in set_problems(study, "study"))


# ---------------------------------------------------------------------------------- the commands


def harness(kind: str, work: Path) -> dict | None:
    """Run tests/kill_harness.py for ``kind`` (several: comma-separated, results in work/KIND)."""
    done = subprocess.run(
        [sys.executable, "-m", "tests.kill_harness", kind, str(work)],
        cwd=REPO,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return None if "," in kind else json.loads((work / "results.json").read_text())


def leftovers(workspace: Path) -> list[str]:
    return sorted(p.name for p in workspace.iterdir() if p.name != "out")


def check_run(out: Path, versions: dict[str, dict]) -> str:
    """The run set in ``out`` is complete and byte for byte one of ``versions``; returns which."""
    assert set_problems(out, "run") == [], set_problems(out, "run")
    summary = json.loads((out / "summary.json").read_text())
    trace = np.load(out / "trace.npz")
    assert len(trace["t"]) in (summary["ticks"], summary["ticks"] + 1)
    files = contents(out)
    matches = [name for name, version in versions.items() if version == files]
    assert matches, f"{out}: neither the old nor the new run"
    return matches[0]


@pytest.mark.slow
def test_run_killed_after_every_step_leaves_the_old_or_the_new_run(tmp_path):
    harness("run,run_fallback", tmp_path)  # one process: the imports paid once
    for kind in ("run", "run_fallback"):
        check_killed_runs(kind, tmp_path / kind)


def check_killed_runs(kind: str, tmp_path: Path) -> None:
    data = json.loads((tmp_path / "results.json").read_text())
    versions = {"old": contents(tmp_path / "old" / "out"), "new": contents(tmp_path / "new" / "out")}
    assert versions["old"] != versions["new"]
    seen = []
    steps = [r["after"] for r in data["results"]]
    assert "run: swap" in steps and "write trace.npz" in steps and "write animation.html" in steps
    for r in data["results"]:
        workspace = Path(r["dir"])
        assert r["exit"] == (0 if r["killed_at"] == "(the command's end)" else 86)
        if kind == "run_fallback" and r["after"] == "run: swap":  # between the two renames
            assert not (workspace / "out").exists() and len(leftovers(workspace)) == 2
            prepare_folder(workspace / "out", "run")  # what the next run does first
        seen.append(check_run(workspace / "out", versions))
        shutil.copytree(workspace, Path(r["dir"] + "_rerun"), symlinks=True)  # as the kill left it
        prepare_folder(workspace / "out", "run")
        assert leftovers(workspace) == [], r
        check_run(workspace / "out", versions)
    swap = steps.index("run: swap") + (kind == "run_fallback")  # the first rename: the old set is put back
    assert seen == ["old"] * swap + ["new"] * (len(steps) - swap), seen
    if kind == "run":  # the next run, after a kill in the middle of the new set and after the swap
        for r in data["results"]:
            if r["after"] in ("write trace.npz", "run: swap"):
                workspace = Path(r["dir"] + "_rerun")
                argv = [str(workspace / "out") if a.endswith("workspace/out") else a for a in data["second"]]
                assert main(argv + ["--no-animation"]) == 0
                assert leftovers(workspace) == [] and set_problems(workspace / "out", "run") == []


def check_ilc(out: Path) -> tuple:
    """The ILC set in ``out`` is complete, its checkpoint and history agree, a finished run has
    its report; returns (records, phase index, finished)."""
    assert set_problems(out, "ilc") == [], set_problems(out, "ilc")
    state = read_checkpoint(out / "checkpoint.json")
    assert state.records
    n = len(state.records[0].theta) - 2
    assert (out / "history.csv").read_text() == history_csv(state.records, n)
    if state.finished:
        report = json.loads((out / "ilc.json").read_text())
        assert report["total_rollouts"] == len(state.records)
        for folder in ("rollout_theta0", "rollout_best"):
            assert (out / folder / "summary.json").exists() and (out / folder / "trace.npz").exists()
    else:
        assert not (out / "ilc.json").exists()
    return len(state.records), state.phase_index, state.finished


@pytest.mark.slow
def test_ilc_killed_after_every_step_leaves_a_checkpoint_and_history_that_agree(tmp_path):
    data = harness("ilc", tmp_path)
    final = check_ilc(tmp_path / "new" / "out")
    assert final[2]
    states, kept = [], {}
    for r in data["results"]:
        workspace = Path(r["dir"])
        kept[r["k"]] = shutil.copytree(workspace, Path(r["dir"] + "_as_killed"), symlinks=True)
        out = workspace / "out"
        if not out.exists():  # killed before the first iteration's set was swapped in
            assert not states, r
            continue
        states.append(check_ilc(out))
        prepare_folder(out, "ilc")
        assert leftovers(workspace) == []
    assert states == sorted(states) and states[-1] == final  # each kill: the last complete set
    assert len(set(states)) == 4  # sweep 1, sweep 2, the phase's end, the finished run

    # resumed after a kill: the uninterrupted result (the second sweep's set half written; swapped
    # in with the old one beside it)
    expected = history_rows(tmp_path / "new" / "out")
    picked = [r for r in data["results"] if r["after"] in ("write checkpoint.json", "ilc: swap")][2:4]
    assert [r["after"] for r in picked] == ["write checkpoint.json", "ilc: swap"]
    for r in picked:
        workspace = Path(r["dir"] + "_resumed")
        shutil.copytree(kept[r["k"]], workspace, symlinks=True)
        argv = [str(workspace / "out") if a.endswith("workspace/out") else a for a in data["second"]]
        assert main(argv + ["--resume", "--no-animation"]) == 0
        assert history_rows(workspace / "out") == expected and leftovers(workspace) == []


def history_rows(out: Path) -> list[list[str]]:
    rows = list(csv.reader((out / "history.csv").read_text().splitlines()))
    wall = rows[0].index("wall_time_s")
    return [row[:wall] + row[wall + 1 :] for row in rows]


def study_rows(out: Path) -> list[list[str]]:
    rows = list(csv.reader((out / "table4.csv").read_text().splitlines()))
    return [row for row in rows[1:] if row[0] == "ours"]


def check_study(out: Path) -> list[str]:
    """The study set is complete; its tables list the manifest's cases, each a finished ILC
    whose rollout count the table shows; returns the tabled cases."""
    assert set_problems(out, "study") == [], set_problems(out, "study")
    cases = json.loads((out / MANIFEST).read_text())["cases"]
    rows = study_rows(out)
    assert len(rows) == len(cases)
    assert (out / "table4.md").read_text().count("(paper)") == len(cases)
    for case, row in zip(cases, rows):
        state = read_checkpoint(out / case / "checkpoint.json")
        assert state.finished
        report = json.loads((out / case / "ilc.json").read_text())
        assert row[-1] == str(report["total_rollouts"])
    return cases


@pytest.mark.slow
def test_study_killed_after_every_step_keeps_tables_and_case_folders_in_agreement(tmp_path):
    data = harness("study", tmp_path)
    assert check_study(tmp_path / "old" / "out") == ["fastkit_star"]
    assert check_study(tmp_path / "new" / "out") == ["fastkit_star", "fastkit_rectangular"]
    seen = []
    for r in data["results"]:
        workspace = Path(r["dir"])
        seen.append(len(check_study(workspace / "out")))
        prepare_folder(workspace / "out", "study")
        assert leftovers(workspace) == []
        case = workspace / "out" / "fastkit_rectangular"
        prepare_folder(case, "ilc")  # the case in progress: a set of its own, tidied by its next writer
        assert not [p for p in case.parent.iterdir() if p.name.startswith(".")]
        if case.exists():
            check_ilc(case)
    assert seen == sorted(seen) and seen[0] == 1 and seen[-1] == 2


# ---------------------------------------------------------------------------------- a full disk

ULIMIT_SCRIPT = """
import resource, shutil, signal, sys
from pathlib import Path
from drake_cable import output_set
from drake_cable.cli import main
from tests.kill_harness import commands

root, limit = Path(sys.argv[1]), int(sys.argv[2])
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
for kind in sys.argv[3:]:  # one process for the three: the imports are paid once
    work = root / kind
    work.mkdir()
    first, second = commands(kind, work)
    if kind == "ilc":  # the old set: the ILC stopped before its final outputs
        def stop(name, seen=[]):
            seen.append(name)
            if seen.count("ilc: begin") == 4:
                raise KeyboardInterrupt
        output_set.STEP_HOOK = stop
        assert main(second) == 130
        output_set.STEP_HOOK = None
        second = second + ["--resume"]
    else:
        assert main(first) == 0
    shutil.copytree(work / "workspace", work / "old", symlinks=True)
    print(f"--- {kind} under the limit:", file=sys.stderr, flush=True)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, hard))  # the soft limit: put back below
    code = main(second)
    resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
    print(f"--- {kind} exit {code}", file=sys.stderr, flush=True)
"""


def test_a_file_size_limit_keeps_the_old_set_and_gives_one_line(tmp_path):
    kinds = ["run", "ilc", "study"]
    done = subprocess.run(
        [sys.executable, "-c", ULIMIT_SCRIPT, str(tmp_path), str(16 * 1024), *kinds],
        cwd=REPO,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr[-3000:]
    for kind in kinds:
        limited = done.stderr.partition(f"--- {kind} under the limit:\n")[2].partition(f"--- {kind} exit ")
        lines = [line for line in limited[0].splitlines() if line.strip()]
        assert limited[2].startswith("2\n"), (kind, done.stderr[-3000:])
        assert (
            len(lines) == 1 and lines[0].startswith("drake-cable: error: ") and "File too large" in lines[0]
        ), (
            kind,
            lines,
        )
        assert "previous outputs" in lines[0]
        assert ".png" in lines[0] or ".npz" in lines[0] or ".json" in lines[0]  # the file that did not fit
        work = tmp_path / kind
        workspace = work / "workspace"
        assert leftovers(workspace) == [], kind
        out = workspace / "out"
        if kind == "run":
            assert contents(out) == contents(work / "old" / "out")
        elif kind == "ilc":  # stopped before its final outputs, which do not fit
            assert contents(out) == contents(work / "old" / "out")
            assert not check_ilc(out)[2]
        else:
            assert check_study(out) == ["fastkit_star"]
            assert contents(out / "fastkit_star") == contents(work / "old" / "out" / "fastkit_star")
