"""Kill a command at every write and rename step of its output sets (a helper of the tests, run
in a process of its own: ``python -m tests.kill_harness KIND[,KIND…] WORKDIR``; writes
``WORKDIR/results.json``, or ``WORKDIR/KIND/results.json`` for several kinds).

The command runs once in this process with ``drake_cable.output_set.STEP_HOOK`` set. At every
step k the process forks: the child performs step k, goes on with the real command and is killed
(``os._exit``) at its next step; the parent waits, copies the workspace as the killed child left
it (``WORKDIR/killed/NNN``), puts the workspace back as it was at step k and goes on itself. One
run of the command thus gives a real kill after every step, from the first write to the removal
of the old set, at about twice the cost of the command. ``WORKDIR/old`` and ``WORKDIR/new`` are
the complete sets before and after.

Kinds (each the shortest run through the paths):
  run    ``drake-cable run bmarm_star --duration 0.3`` over a 0.2 s run;
  run_fallback  the same with the atomic exchange unavailable (the two-rename swap);
  ilc    ``drake-cable ilc fastkit_helix`` (particle swarm, 2 particles, 2 sweeps, 0.2 s);
  study  the quick study of two FASTKIT cases over the study of the first one.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import yaml

from drake_cable import output_set
from drake_cable.cli import main

REPO = Path(__file__).resolve().parents[1]
KILLED = 86
ILC_ARGS = [
    "--set", "ilc.optimizer=particle_swarm", "--set", "ilc.particle_swarm.particles=2",
    "--set", "ilc.particle_swarm.iterations=2", "--no-progress",
]  # fmt: skip


def study_file(folder: Path, cases: list[str], name: str) -> Path:
    """diagrams/table4.yaml cut to ``cases``, 0.2 s quick runs."""
    data = yaml.safe_load((REPO / "diagrams" / "table4.yaml").read_text())
    data["cases"] = [c for c in data["cases"] if c["name"] in cases]
    data["quick_duration"] = 0.2
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def commands(kind: str, work: Path):
    """(the command making the old set or None, the command under test) as main() argument lists."""
    out = str(work / "workspace" / "out")
    if kind in ("run", "run_fallback"):
        base = ["run", "bmarm_star", "--out", out, "--no-progress"]
        return base + ["--duration", "0.2"], base + ["--duration", "0.3"]
    if kind == "ilc":
        return None, ["ilc", "fastkit_helix", "--duration", "0.2", "--out", out, *ILC_ARGS]
    if kind == "study":
        one = study_file(work, ["fastkit_star"], "one.yaml")
        two = study_file(work, ["fastkit_star", "fastkit_rectangular"], "two.yaml")
        pso = ["--set", "ilc.optimizer=particle_swarm", "--set", "ilc.particle_swarm.particles=2"]
        pso += ["--set", "ilc.particle_swarm.iterations=1", "--quick", "--no-progress"]
        return ["study", str(one), "--out", out, *pso], ["study", str(two), "--out", out, *pso]
    raise SystemExit(f"unknown kind {kind!r}")


def kill_at_every_step(workspace: Path, killed: Path, argv: list[str]) -> list[dict]:
    """Run ``main(argv)`` with a kill after every step (see the module docstring)."""
    parent = os.getpid()
    results: list[dict] = []
    names: list[str] = []

    def hook(name: str) -> None:
        if os.getpid() != parent:  # a child at its next step: killed here
            (killed / f"{len(names) - 1:03d}.step").write_text(name)
            os._exit(KILLED)
        k = len(names)
        names.append(name)
        snapshot = killed / "snapshot"
        shutil.copytree(workspace, snapshot, symlinks=True)
        pid = os.fork()
        if pid == 0:
            return  # the child performs step k and goes on
        _, status = os.waitpid(pid, 0)
        code = os.waitstatus_to_exitcode(status)
        marker = killed / f"{k:03d}.step"
        next_step = marker.read_text() if marker.exists() else "(the command's end)"
        shutil.copytree(workspace, killed / f"{k:03d}", symlinks=True)
        results.append(
            {"k": k, "after": name, "killed_at": next_step, "exit": code, "dir": str(killed / f"{k:03d}")}
        )
        shutil.rmtree(workspace)
        snapshot.rename(workspace)

    output_set.STEP_HOOK = hook
    try:
        code = main(argv)
    except BaseException:  # noqa: BLE001 - a child must never return into the caller
        if os.getpid() != parent:
            os._exit(1)
        raise
    finally:
        if os.getpid() == parent:
            output_set.STEP_HOOK = None
    if os.getpid() != parent:  # a child forked at the last step: the command ended
        os._exit(code)
    if code != 0:
        raise SystemExit(f"the command failed ({code})")
    return results


def run(kind: str, work: Path) -> dict:
    workspace = work / "workspace"
    killed = work / "killed"
    for folder in (workspace, killed):
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
    exchange = output_set._exchange
    if kind == "run_fallback":
        output_set._exchange = lambda a, b: False
    try:
        first, second = commands(kind, work)
        if first is not None:
            assert main(first) == 0
        shutil.rmtree(work / "old", ignore_errors=True)
        shutil.copytree(workspace, work / "old", symlinks=True)
        results = kill_at_every_step(workspace, killed, second)
    finally:
        output_set._exchange = exchange
    shutil.rmtree(work / "new", ignore_errors=True)
    shutil.copytree(workspace, work / "new", symlinks=True)
    return {"kind": kind, "first": first, "second": second, "results": results}


if __name__ == "__main__":
    for kind in sys.argv[1].split(","):  # several kinds: one process, the imports paid once
        work = Path(sys.argv[2]) / kind if "," in sys.argv[1] else Path(sys.argv[2])
        work.mkdir(parents=True, exist_ok=True)
        (work / "results.json").write_text(json.dumps(run(kind, work)))
