"""The ILC checkpoint: a generated corpus of corrupted and foreign checkpoints
(tests/misuse_cases.py) is refused by ``drake-cable ilc --resume`` with one line naming the file,
what is wrong and how to proceed, the checkpoint kept as it was; a valid one round-trips; the
resume rules hold (no --resume over a run, no resume without a checkpoint)."""

import json
import shutil

import pytest

from drake_cable import output_set
from drake_cable.cli import main
from drake_cable.learning.checkpoint import RESTART_HINT, ILCError, read_checkpoint
from tests.kill_harness import ILC_ARGS
from tests.misuse_cases import (
    checkpoint_corruptions,
    classify,
    fingerprint_of,
    folder_corruptions,
    write_corruption,
)


def ilc_argv(out):
    return ["ilc", "fastkit_helix", "--duration", "0.2", "--out", str(out), *ILC_ARGS]


@pytest.fixture(scope="module")
def unfinished(tmp_path_factory):
    """An ILC folder stopped after its sweeps, before its final outputs (resuming it is cheap)."""
    out = tmp_path_factory.mktemp("ilc") / "base"
    seen = []

    def stop(name):
        seen.append(name)
        if seen.count("ilc: begin") == 4:
            raise KeyboardInterrupt

    output_set.STEP_HOOK = stop
    try:
        assert main(ilc_argv(out)) == 130
    finally:
        output_set.STEP_HOOK = None
    assert not read_checkpoint(out / "checkpoint.json").finished
    return out


def test_a_valid_checkpoint_reads_back_as_written(unfinished):
    path = unfinished / "checkpoint.json"
    state = read_checkpoint(path)
    assert json.loads(state.to_json()) == json.loads(path.read_text())


def test_every_corruption_is_refused_in_one_line_and_the_folder_is_kept(unfinished, tmp_path, capsys):
    valid = (unfinished / "checkpoint.json").read_bytes()
    cases = folder_corruptions(valid, (unfinished / "history.csv").read_bytes())
    assert len(checkpoint_corruptions(valid)) >= 30 and len(cases) >= 38
    outcomes = {}
    for i, (name, target, content) in enumerate(cases):
        out = shutil.copytree(unfinished, tmp_path / f"case{i}")
        path = out / target
        write_corruption(path, content)
        before = {f: fingerprint_of(out / f) for f in ("checkpoint.json", "history.csv")}
        capsys.readouterr()
        try:
            code = main([*ilc_argv(out), "--resume"])
            err = capsys.readouterr().err
            verdict = classify(code, err, names=str(path))
        except BaseException as exc:  # noqa: BLE001 - anything out of main() is a traceback
            verdict, err = "traceback", repr(exc)
        if verdict == "clear" and {f: fingerprint_of(out / f) for f in before} != before:
            verdict = "folder changed"
        if verdict == "clear" and "hint: " not in err:
            verdict = "no hint"
        outcomes[name] = (verdict, err.strip())
    bad = {k: v for k, v in outcomes.items() if v[0] != "clear"}
    assert not bad, "\n".join(f"{k}: {v}" for k, v in bad.items())


@pytest.mark.parametrize(
    "name, says",
    [
        ("empty", "empty checkpoint"),
        ("truncated to 50 %", "broken JSON"),
        ("[]", "expected a JSON object, got a list"),
        ("null", "expected a JSON object, got null"),
        ("fingerprint only", "version: missing"),
        ("finished 'no'", "finished: expected true or false, got text"),
        ("a duplicate key", "'version' appears twice"),
        ("nested 100 000 deep", "nested deeper"),
        ("latin-1 text", "not UTF-8"),
        ("sparse 1 GiB", "1024 MiB, more than any checkpoint"),
        ("optimizer state incomplete", "optimizer: not an optimiser state"),
        ("history_rows disagree", "history_rows: 999 for"),
    ],
)
def test_the_message_says_what_is_wrong(unfinished, tmp_path, name, says):
    content = dict(checkpoint_corruptions((unfinished / "checkpoint.json").read_bytes()))[name]
    path = tmp_path / "checkpoint.json"
    write_corruption(path, content)
    with pytest.raises(ILCError) as info:
        read_checkpoint(path)
    assert str(path) in info.value.message and says in info.value.message
    assert info.value.hint == RESTART_HINT


def test_a_checkpoint_of_another_scenario_is_refused_with_what_to_do(unfinished, tmp_path, capsys):
    out = shutil.copytree(unfinished, tmp_path / "other")
    argv = ["ilc", "fastkit_helix", "--duration", "0.3", "--out", str(out), *ILC_ARGS, "--resume"]
    assert main(argv) == 2
    err = capsys.readouterr().err.splitlines()
    assert "different settings" in err[0] and str(out / "checkpoint.json") in err[0]
    assert err[1].startswith("hint: resume it with the scenario and settings it started with")


def test_resume_needs_a_checkpoint_and_a_checkpoint_needs_resume(unfinished, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main([*ilc_argv(empty), "--resume"]) == 2
    assert "no ILC run to resume" in capsys.readouterr().err
    assert list(empty.iterdir()) == []
    assert main(ilc_argv(unfinished)) == 2
    err = capsys.readouterr().err
    assert "already holds an ILC run" in err and "pass --resume" in err


def test_a_bad_worker_count_is_an_error_before_anything_runs(tmp_path):
    from drake_cable.errors import ScenarioError
    from drake_cable.learning.ilc import run_ilc
    from drake_cable.scenario import load_scenario

    with pytest.raises(ScenarioError, match="workers: must be an integer in"):
        run_ilc(load_scenario("fastkit_helix"), tmp_path / "w", workers=0)
    assert not (tmp_path / "w").exists()


def test_the_resumed_run_finishes_over_leftovers_and_the_checkpoint_says_so(unfinished, tmp_path):
    out = shutil.copytree(unfinished, tmp_path / "resumed")
    valid = (out / "checkpoint.json").read_bytes()
    dead = 2**22 + 4321  # above pid_max's default: a writer that no longer runs
    leftover = tmp_path / f".resumed.tmp-{dead}-0123abcd"  # a killed writer's half-written set
    leftover.mkdir()
    (leftover / "checkpoint.json").write_bytes(valid[: len(valid) // 3])
    (out / "checkpoint.json.tmp").write_bytes(valid[:100])  # an older drake-cable's partial write
    assert main([*ilc_argv(out), "--resume", "--no-animation"]) == 0
    assert not leftover.exists() and not (out / "checkpoint.json.tmp").exists()
    state = read_checkpoint(out / "checkpoint.json")
    assert state.finished and json.loads((out / "ilc.json").read_text())["total_rollouts"] == len(
        state.records
    )
    assert output_set.set_problems(out, "ilc") == []
