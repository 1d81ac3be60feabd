"""The command line's errors: a generated corpus of misuses of every subcommand (tests/misuse_cases.py)
gives one-line errors, no traceback and no hang, in process and through the real entry point;
an unexpected error says where to report it and keeps its traceback in a log."""

import signal
import subprocess
import sys
from pathlib import Path

import pytest

from drake_cable import cli, cli_errors
from drake_cable.cli import main
from drake_cable.output_set import OutputSet
from tests.misuse_cases import classify, cli_misuses

REPO = Path(__file__).resolve().parents[1]
#: One generous limit for the whole corpus, only to catch a hang (no per-case verdict on time).
CORPUS_TIMEOUT_S = 600


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang


def test_the_corpus_covers_every_subcommand(tmp_path):
    cases = cli_misuses(tmp_path)
    assert len(cases) >= 40
    commands = {c.argv[0] for c in cases if c.argv}
    assert {
        "run",
        "describe",
        "show",
        "study",
        "ilc",
        "emulate",
        "bench",
        "import",
        "try",
        "compile",
    } <= commands


def test_every_misuse_gives_one_clear_line_in_process(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a default output folder (runs/...) must not land in the repo
    cases = cli_misuses(tmp_path / "files")
    outcomes = {}
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CORPUS_TIMEOUT_S)
    try:
        for case in cases:
            capsys.readouterr()
            try:
                code = main(case.argv)
                err = capsys.readouterr().err
                outcomes[case.name] = (classify(code, err), err)
            except _Hang:
                outcomes[case.name] = ("hang", "")
                break
            except BaseException as exc:  # noqa: BLE001 - anything out of main() is a traceback
                outcomes[case.name] = ("traceback", repr(exc))
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    bad = {name: outcome for name, outcome in outcomes.items() if outcome[0] != "clear"}
    assert len(outcomes) == len(cases) and not bad, "\n".join(f"{k}: {v}" for k, v in bad.items())
    assert not (tmp_path / "runs").exists()  # nothing ran far enough to write outputs
    assert not (tmp_path / "files" / "out").exists()


@pytest.mark.parametrize(
    "name",
    ["no command", "run: --out /proc/x", "ilc --workers '0'"],  # argparse's, ours, a range's
)
def test_the_real_entry_point_gives_the_same_one_line(tmp_path, name):
    cases = {c.name: c for c in cli_misuses(tmp_path / "files")}
    exe = Path(sys.executable).with_name("drake-cable")
    done = subprocess.run(
        [str(exe), *cases[name].argv], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert classify(done.returncode, done.stderr) == "clear", done.stderr
    assert done.stdout == "" or "Traceback" not in done.stdout


def test_an_argparse_error_is_one_line_with_a_hint(capsys):
    assert main(["run", "bmarm_star", "--duration", "abc"]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        "drake-cable run: error: argument --duration: expected a number, got 'abc'",
        "hint: drake-cable run --help lists the arguments",
    ]


def test_help_still_prints_and_exits_zero(capsys):
    assert main(["run", "--help"]) == 0
    assert "--duration" in capsys.readouterr().out


def test_an_internal_error_names_where_to_report_it_and_logs_the_traceback(tmp_path, capsys, monkeypatch):
    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setitem(cli.COMMANDS, "describe", broken)
    monkeypatch.setattr(cli_errors.tempfile, "gettempdir", lambda: str(tmp_path))
    assert main(["describe", "bmarm"]) == 3
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and err[0] == "drake-cable: internal error: ZeroDivisionError: a bug"
    assert "report it" in err[1] and cli_errors.REPORT_TO in err[1]
    log = Path(err[1].split("the traceback is in ")[1].split(";")[0])
    assert log.parent == tmp_path and "Traceback (most recent call last)" in log.read_text()
    assert "ZeroDivisionError: a bug" in log.read_text()


def test_an_internal_error_of_a_run_logs_into_its_output_folder(tmp_path, capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise KeyError("oops")

    monkeypatch.setattr(cli, "run_scenario", broken)
    out = tmp_path / "runs" / "new"  # not there yet: made for the log
    assert main(["run", "bmarm_star", "--out", str(out), "--no-progress"]) == 3
    log = out / "drake-cable-error.log"
    assert "Traceback (most recent call last)" in log.read_text() and "KeyError: 'oops'" in log.read_text()
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and str(log) in err[1] and "Traceback" not in "".join(err)
    with OutputSet(out, "run") as s:  # the folder's next set: the log is no part of it
        (s.path / "summary.json").write_text("{}")
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "summary.json"]


def test_a_long_message_is_cut_to_one_line(capsys):
    assert cli_errors.print_error("x" * 5000 + "\nsecond line") == 2
    line = capsys.readouterr().err.splitlines()
    assert len(line) == 1 and len(line[0]) <= len("drake-cable: error: ") + cli_errors.MAX_MESSAGE


@pytest.mark.parametrize("where", ["/proc/x", "FILE", "FILE/sub", "/dev/null"])
def test_a_bad_out_is_refused_before_anything_runs(tmp_path, capsys, monkeypatch, where):
    (tmp_path / "FILE").write_text("x")
    out = where.replace("FILE", str(tmp_path / "FILE"))

    def nothing_may_run(*args, **kwargs):
        raise AssertionError("a simulation started")

    monkeypatch.setattr("drake_cable.runner.build_closed_loop", nothing_may_run)
    monkeypatch.setattr("drake_cable.learning.ilc.make_executor", nothing_may_run)
    monkeypatch.setattr("drake_cable.study.run_ilc", nothing_may_run)
    for argv in (
        ["run", "bmarm_star", "--out", out],
        ["ilc", "fastkit_helix", "--out", out],
        ["study", "table4", "--quick", "--out", out],
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.splitlines()
        assert err[0].startswith("drake-cable: error: output folder ") and out in err[0], err
    assert (tmp_path / "FILE").read_text() == "x"


def test_compile_runs_every_kernel_family_once_and_says_so(capsys):
    assert main(["compile"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(" ...")[0] for line in lines[:-1]] == [
        f"compile [{i}/{len(cli.COMPILE_RUNS)}] {run[1]}" for i, run in enumerate(cli.COMPILE_RUNS, 1)
    ]
    assert lines[-1].startswith("compiled: every kernel family is in numba's cache")
    # the hardware stack is among them (its frames and the emulator's physics are kernels too)
    assert any("--emulate" in run for run in cli.COMPILE_RUNS)
