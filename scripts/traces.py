"""Record and compare the regression traces used when code moves (see docs/performance.md and
the notes on the architecture issue): the five Table III scenarios, the first two ILC iterations
of both ILC scenarios, one quick study case and (with ``--hardware``) one hardware run in
lock-step against the emulator.

Only the ``drake-cable`` command line is used, so the same script records old and new code:

    python scripts/traces.py record DIR [--drake-cable PATH] [--hardware] [--only NAME ...] [--nudge]
    python scripts/traces.py compare OLD_DIR NEW_DIR [--floor NUDGED_DIR]

``compare`` prints, per case and file, whether the numbers are bit-identical or the largest
absolute difference. Wall-clock entries (tick and solve times, loop timings, wall times) are left
out of the comparison; everything else must match.

The **rounding floor**: ``record --nudge`` records the Table III and ILC cases with every non-zero
coordinate of the start pose q0 moved up by one ulp (``--set q_initial=[...]``; the study and
hardware cases are left out). That is the smallest change any code change can make, so
``compare OLD NEW --floor NUDGED`` prints beside each difference the difference the nudge alone
makes (OLD against NUDGED): a change that only reorders arithmetic should stay near it. On a
sensitive closed loop it is far above 1e-12 (spiderarm_rose: ~3e-8 N in the actuation).
"""

from __future__ import annotations

import argparse
import csv
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

TABLE3 = ["bmarm_star", "bmarm_star_twisted", "bmarm_star_twisted_avoid", "spiderarm_rose", "fastkit_helix"]
ILC = ["spiderarm_rose_ilc", "bmarm_helix_ilc"]
STUDY_CASE = "bmarm_star"
WALL_CLOCK_DIAGNOSTICS = ("solve_time", "tick_time")
WALL_CLOCK_CSV = ("wall_time_s",)


def _run(cmd: list[str]) -> None:
    print("+", " ".join(cmd), flush=True)
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: a run that failed as a recorded result
        sys.stdout.write(done.stdout)
        sys.stderr.write(done.stderr)
        raise SystemExit(f"command failed with exit code {done.returncode}")


def _one_case_study(repo: Path, folder: Path) -> Path:
    """A copy of diagrams/table4.yaml holding only the study case, next to the scenarios it names."""
    import yaml

    data = yaml.safe_load((repo / "diagrams" / "table4.yaml").read_text())
    data["cases"] = [c for c in data["cases"] if c["name"] == STUDY_CASE]
    path = folder / "study_one_case.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def nudged_start(name: str) -> list[str]:
    """``--set q_initial=[...]`` with every non-zero coordinate of scenario ``name``'s q0 (model
    order) moved up by one ulp (printed exactly: Python's shortest round-trip repr)."""
    from drake_cable.closed_loop import build_closed_loop
    from drake_cable.scenario import load_scenario

    q0 = build_closed_loop(load_scenario(name)).q0
    nudged = [float(np.nextafter(x, np.inf)) if x != 0.0 else 0.0 for x in q0]
    return ["--set", "q_initial=[" + ", ".join(repr(x) for x in nudged) + "]"]


def record(out: Path, exe: str, hardware: bool, only: list[str] | None, nudge: bool = False) -> None:
    repo = Path(__file__).resolve().parents[1]
    out.mkdir(parents=True, exist_ok=True)

    def wanted(name: str) -> bool:
        return not only or name in only

    def start(name: str) -> list[str]:
        return nudged_start(name) if nudge else []

    for name in TABLE3:
        if wanted(name):
            _run([exe, "run", name, "--out", str(out / name), "--no-progress"] + start(name))
    for name in ILC:
        if wanted(name):
            target = out / name
            shutil.rmtree(target, ignore_errors=True)
            _run([exe, "ilc", name, "--iterations", "2", "--out", str(target), "--no-progress"] + start(name))
    if nudge:
        print("--nudge: the study and hardware cases are not recorded")
        return
    if wanted("study"):
        target = out / "study"
        shutil.rmtree(target, ignore_errors=True)
        with tempfile.TemporaryDirectory() as tmp:
            study = _one_case_study(repo, Path(tmp))
            # the study file names scenarios by name (shipped): no relative paths to resolve
            _run([exe, "study", str(study), "--quick", "--out", str(target), "--no-progress"])
    if hardware and wanted("hardware"):
        _run(
            [exe, "run", "bmarm_helix_hardware", "--emulate", "--lockstep", "--duration", "2"]
            + ["--out", str(out / "hardware"), "--no-progress"]
        )


def _compare_npz(a: Path, b: Path) -> tuple[str, float]:
    """(verdict, largest absolute difference) of two trace files."""
    A, B = np.load(a, allow_pickle=False), np.load(b, allow_pickle=False)
    keys = sorted(set(A.files) | set(B.files))
    worst = 0.0
    problems = []
    for key in keys:
        if key.startswith("loop_"):
            continue
        if key not in A.files or key not in B.files:
            problems.append(f"{key} only in {'old' if key in A.files else 'new'}")
            continue
        x, y = A[key], B[key]
        if x.dtype.kind in "USO" or y.dtype.kind in "USO":
            if not np.array_equal(x, y):
                problems.append(f"{key} differs")
            continue
        if key == "diagnostics" and "diagnostics_names" in A.files:
            names = list(A["diagnostics_names"])
            keep = [i for i, nm in enumerate(names) if nm not in WALL_CLOCK_DIAGNOSTICS]
            x, y = x[:, keep], y[:, keep]
        if x.shape != y.shape:
            problems.append(f"{key} shape {x.shape} vs {y.shape}")
            continue
        same = np.array_equal(x, y, equal_nan=True)
        if not same:
            finite = np.isfinite(x) & np.isfinite(y)
            if not np.array_equal(np.isnan(x), np.isnan(y)):
                problems.append(f"{key}: NaN pattern differs")
            d = float(np.max(np.abs(x[finite] - y[finite]))) if finite.any() else 0.0
            worst = max(worst, d)
    if problems:
        return "DIFFERENT: " + "; ".join(problems) + (f" (max |d| {worst:.3g})" if worst else ""), worst
    return ("bit-identical" if worst == 0.0 else f"max |d| = {worst:.3g}"), worst


def _compare_csv(a: Path, b: Path) -> tuple[str, float]:
    """(verdict, largest absolute difference) of two CSV files."""
    ra = list(csv.DictReader(a.open()))
    rb = list(csv.DictReader(b.open()))
    if len(ra) != len(rb):
        return f"DIFFERENT: {len(ra)} vs {len(rb)} rows", float("inf")
    worst = 0.0
    for x, y in zip(ra, rb):
        for key in x:
            if key in WALL_CLOCK_CSV:
                continue
            if x[key] == y.get(key):
                continue
            try:
                fx, fy = float(x[key]), float(y[key])
            except (TypeError, ValueError):
                return f"DIFFERENT: {key} {x[key]!r} vs {y.get(key)!r}", float("inf")
            if np.isnan(fx) and np.isnan(fy):
                continue
            worst = max(worst, abs(fx - fy))
    return ("bit-identical" if worst == 0.0 else f"max |d| = {worst:.3g}"), worst


def _compare_file(a: Path, b: Path) -> tuple[str, float]:
    return _compare_npz(a, b) if a.suffix == ".npz" else _compare_csv(a, b)


def compare(old: Path, new: Path, floor: Path | None = None) -> int:
    bad = 0
    for path in sorted(old.rglob("*")):
        if path.suffix not in (".npz", ".csv") or path.name.startswith("table4"):
            continue
        rel = path.relative_to(old)
        other = new / rel
        if not other.exists():
            print(f"{rel}: MISSING in {new}")
            bad += 1
            continue
        verdict, worst = _compare_file(path, other)
        bad += verdict.startswith("DIFFERENT")
        nudged = floor / rel if floor is not None else None
        if nudged is not None and nudged.exists():
            _, noise = _compare_file(path, nudged)
            ratio = "" if noise == 0.0 or worst == 0.0 else f", {worst / noise:.2g}× the floor"
            verdict += f" (rounding floor: max |d| = {noise:.3g}{ratio})"
        print(f"{rel}: {verdict}")
    return 1 if bad else 0


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("record")
    p.add_argument("out", type=Path)
    p.add_argument("--drake-cable", default=str(Path(sys.executable).with_name("drake-cable")))
    p.add_argument("--hardware", action="store_true", help="also the lock-step hardware run")
    p.add_argument("--only", nargs="+", help="case names (Table III names, ILC names, study, hardware)")
    p.add_argument("--nudge", action="store_true", help="q0 one ulp up: the rounding floor (see above)")
    p = sub.add_parser("compare")
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    p.add_argument("--floor", type=Path, help="a --nudge recording of OLD's code: print the rounding floor")
    args = parser.parse_args()
    if args.command == "record":
        record(args.out, args.drake_cable, args.hardware, args.only, args.nudge)
        return 0
    return compare(args.old, args.new, args.floor)


if __name__ == "__main__":
    sys.exit(main())
