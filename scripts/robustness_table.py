"""Measure two rows of issue 13's table on any drake-cable tree (this one, or an older commit
unpacked somewhere): "CLI misuse" and "ILC checkpoint / resume / disk full".

Every case runs the tree's command line in a process of its own (``python -m drake_cable.cli``
with ``PYTHONPATH=TREE``) and is classified as in tests/misuse_cases.py (hang, traceback,
accepted, clear, unclear). A disk-full case is clear only if, besides one line, the folder keeps
a consistent set (see ``consistent``).

    python scripts/robustness_table.py WORKDIR [--tree TREE] [--only cli|ilc] [--timeout S]

Prints one table row per part and writes WORKDIR/cases.json (every case's class and stderr).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import zipfile
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tests.misuse_cases import (  # noqa: E402
    classify,
    cli_misuses,
    fingerprint_of,
    folder_corruptions,
    prepare,
    write_corruption,
)

ILC = ["ilc", "fastkit_helix", "--duration", "0.2", "--no-progress", "--no-animation"]
ILC += ["--set", "ilc.optimizer=particle_swarm", "--set", "ilc.particle_swarm.particles=2"]
ILC += ["--set", "ilc.particle_swarm.iterations=2"]


class Runner:
    def __init__(self, tree: Path, cwd: Path, timeout: float):
        self.env = dict(os.environ, PYTHONPATH=str(tree), LCM_DEFAULT_URL="memq://", MPLBACKEND="Agg")
        self.cwd = cwd
        self.timeout = timeout

    def __call__(self, argv: list[str], limit: int | None = None) -> tuple[int | None, str, bool]:
        def limited():
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

        try:
            done = subprocess.run(
                [sys.executable, "-m", "drake_cable.cli", *argv],
                cwd=self.cwd,
                env=self.env,
                capture_output=True,
                text=True,
                timeout=self.timeout,
                preexec_fn=limited if limit else None,
            )
        except subprocess.TimeoutExpired as exc:
            err = exc.stderr.decode(errors="replace") if isinstance(exc.stderr, bytes) else exc.stderr or ""
            return None, err, True
        return done.returncode, done.stderr, False


def _whole(path: Path) -> bool:
    """A written file is whole: JSON parses, a PNG ends with IEND, an npz opens."""
    try:
        if path.suffix == ".json":
            json.loads(path.read_text())
        elif path.suffix == ".png":
            return path.read_bytes().endswith(b"IEND\xaeB`\x82")
        elif path.suffix == ".npz":
            with zipfile.ZipFile(path) as z:
                return z.testzip() is None
    except (OSError, ValueError, zipfile.BadZipFile):
        return False
    return True


def consistent(out: Path) -> bool:
    """An output folder an interrupted write may leave: nothing, or whole files with no
    temporary leftovers, and an ILC's checkpoint and history that agree."""
    if not out.exists():
        return True
    leftovers = [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]
    files = [p for p in out.rglob("*") if p.is_file()]
    if leftovers or any(p.name.endswith(".tmp") or p.name.startswith(".") for p in files):
        return False
    if not all(_whole(p) for p in files):
        return False
    for checkpoint in out.rglob("checkpoint.json"):
        history = checkpoint.with_name("history.csv")
        state = json.loads(checkpoint.read_text())
        if not history.exists() or len(history.read_text().splitlines()) != 1 + len(state["records"]):
            return False
    for history in out.rglob("history.csv"):
        if not history.with_name("checkpoint.json").exists():
            return False
    return True


def cli_row(run: Runner, work: Path) -> list[dict]:
    cases = cli_misuses(work / "files")
    results = []
    for case in cases:
        code, err, hung = run(case.argv)
        results.append(
            {"case": case.name, "class": classify(code, err, timed_out=hung), "stderr": err[-600:]}
        )
        print(f"  {results[-1]['class']:9} {case.name}", flush=True)
    return results


def ilc_row(run: Runner, work: Path) -> list[dict]:
    results = []

    def record(name, verdict, err):
        results.append({"case": name, "class": verdict, "stderr": err[-600:]})
        print(f"  {verdict:9} {name}", flush=True)

    base = work / "base"
    shutil.rmtree(base, ignore_errors=True)
    code, err, _ = run([*ILC, "--out", str(base)])
    assert code == 0, err
    valid = (base / "checkpoint.json").read_bytes()
    for i, (name, target, content) in enumerate(
        folder_corruptions(valid, (base / "history.csv").read_bytes())
    ):
        out = shutil.copytree(base, work / f"corrupt{i}", symlinks=True)
        path = out / target
        write_corruption(path, content)
        before = {f: fingerprint_of(out / f) for f in ("checkpoint.json", "history.csv")}
        code, err, hung = run([*ILC, "--out", str(out), "--resume"])
        verdict = classify(code, err, timed_out=hung, names=str(path))
        if verdict == "clear" and {f: fingerprint_of(out / f) for f in before} != before:
            verdict = "unclear"
        if content == "fifo":
            path.unlink()
        shutil.rmtree(out, ignore_errors=True)
        record(f"{target}: {name}", verdict, err)
    empty = work / "empty"
    empty.mkdir(exist_ok=True)
    for name, argv in [
        ("--resume on an empty folder", [*ILC, "--out", str(empty), "--resume"]),
        ("--resume on a missing folder", [*ILC, "--out", str(work / "missing"), "--resume"]),
        ("--workers 0", [*ILC, "--out", str(work / "w0"), "--workers", "0"]),
        ("--iterations 0", [*ILC, "--out", str(work / "i0"), "--iterations", "0"]),
        ("--duration -1", [*ILC, "--out", str(work / "d1"), "--duration", "-1"]),
        ("run over a finished ILC with --resume missing", [*ILC, "--out", str(base)]),
    ]:
        code, err, hung = run(argv)
        record(name, classify(code, err, timed_out=hung), err)
    # disk full: a file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored) while writing over an old set
    old_run = work / "old_run"
    shutil.rmtree(old_run, ignore_errors=True)
    run(["run", "bmarm_star", "--duration", "0.2", "--no-progress", "--out", str(old_run)])
    before = {p.name: p.read_bytes() for p in old_run.iterdir()}
    code, err, hung = run(
        ["run", "bmarm_star", "--duration", "0.3", "--no-progress", "--out", str(old_run)], 16384
    )
    after = {p.name: p.read_bytes() for p in old_run.iterdir()} if old_run.exists() else {}
    verdict = classify(code, err, timed_out=hung)
    if verdict == "clear" and (after != before or not consistent(old_run)):
        verdict = "unclear"
    record("disk full: run over an old run (16 KiB files)", verdict, err)
    for name, limit in (("ILC outputs", 16384), ("ILC checkpoint", 3000)):
        out = work / f"full_{limit}"
        shutil.rmtree(out, ignore_errors=True)
        code, err, hung = run([*ILC, "--out", str(out)], limit)
        verdict = classify(code, err, timed_out=hung)
        if verdict == "clear" and not consistent(out):
            verdict = "unclear"
        record(f"disk full: {name} ({limit} B files)", verdict, err)
    study = prepare(work / "files")["mini_study"]
    out = work / "full_study"
    shutil.rmtree(out, ignore_errors=True)
    argv = ["study", str(study), "--quick", "--no-progress", "--no-animation", "--out", str(out)]
    argv += ["--set", "ilc.optimizer=particle_swarm", "--set", "ilc.particle_swarm.particles=2"]
    code, err, hung = run([*argv, "--set", "ilc.particle_swarm.iterations=1"], 16384)
    verdict = classify(code, err, timed_out=hung)
    if verdict == "clear" and not consistent(out):
        verdict = "unclear"
    record("disk full: study (16 KiB files)", verdict, err)
    return results


def row(label: str, results: list[dict]) -> str:
    c = Counter(r["class"] for r in results)
    return (
        f"| {label} | {len(results)} | {c['clear']} | {c['traceback']} | {c['hang']} | {c['accepted']} | "
        f"{c['unclear']} |"
    )


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("work", type=Path)
    parser.add_argument("--tree", type=Path, default=REPO)
    parser.add_argument("--only", choices=["cli", "ilc"])
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    run = Runner(args.tree.resolve(), args.work, args.timeout)
    parts = {}
    if args.only in (None, "cli"):
        parts["CLI misuse (every subcommand)"] = cli_row(run, args.work)
    if args.only in (None, "ilc"):
        parts["ILC checkpoint / resume / disk full"] = ilc_row(run, args.work)
    (args.work / "cases.json").write_text(json.dumps(parts, indent=1))
    print("| path | tried | clear error | raw traceback | hang | wrongly accepted | other refusal |")
    print("|---|---|---|---|---|---|---|")
    for label, results in parts.items():
        print(row(label, results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
