"""Record and compare the regression traces used when code moves (see docs/performance.md and
the notes on the architecture issue): the five Table III scenarios, the first two ILC iterations
of both ILC scenarios, one quick study case and (with ``--hardware``) one hardware run in
lock-step against the emulator.

Only the ``drake-cable`` command line is used, so the same script records old and new code:

    python scripts/traces.py record DIR [--drake-cable PATH] [--hardware] [--only NAME ...]
    python scripts/traces.py compare OLD_DIR NEW_DIR

``compare`` prints, per case and file, whether the numbers are bit-identical or the largest
absolute difference. Wall-clock entries (tick and solve times, loop timings, wall times) are left
out of the comparison; everything else must match.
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


def record(out: Path, exe: str, hardware: bool, only: list[str] | None) -> None:
    repo = Path(__file__).resolve().parents[1]
    out.mkdir(parents=True, exist_ok=True)

    def wanted(name: str) -> bool:
        return not only or name in only

    for name in TABLE3:
        if wanted(name):
            _run([exe, "run", name, "--out", str(out / name), "--no-progress"])
    for name in ILC:
        if wanted(name):
            target = out / name
            shutil.rmtree(target, ignore_errors=True)
            _run([exe, "ilc", name, "--iterations", "2", "--out", str(target), "--no-progress"])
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


def _compare_npz(a: Path, b: Path) -> str:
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
        return "DIFFERENT: " + "; ".join(problems) + (f" (max |d| {worst:.3g})" if worst else "")
    return "bit-identical" if worst == 0.0 else f"max |d| = {worst:.3g}"


def _compare_csv(a: Path, b: Path) -> str:
    ra = list(csv.DictReader(a.open()))
    rb = list(csv.DictReader(b.open()))
    if len(ra) != len(rb):
        return f"DIFFERENT: {len(ra)} vs {len(rb)} rows"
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
                return f"DIFFERENT: {key} {x[key]!r} vs {y.get(key)!r}"
            if np.isnan(fx) and np.isnan(fy):
                continue
            worst = max(worst, abs(fx - fy))
    return "bit-identical" if worst == 0.0 else f"max |d| = {worst:.3g}"


def compare(old: Path, new: Path) -> int:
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
        verdict = _compare_npz(path, other) if path.suffix == ".npz" else _compare_csv(path, other)
        bad += verdict.startswith("DIFFERENT")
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
    p = sub.add_parser("compare")
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    args = parser.parse_args()
    if args.command == "record":
        record(args.out, args.drake_cable, args.hardware, args.only)
        return 0
    return compare(args.old, args.new)


if __name__ == "__main__":
    sys.exit(main())
