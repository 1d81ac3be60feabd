"""Compile the project's numba kernels into their on-disk cache, in one process.

Numba caches each compiled kernel beside its source (``__pycache__``, per Python and numba
version), so the first process that runs a kernel compiles it and every later one loads it. A
test run on a fresh venv starts its xdist workers together and each compiles the same kernels;
running this once first leaves them all to load. It runs short versions of the shipped paths that
between them reach every kernel family: the reactive tick with and without interference
avoidance and swivel pulleys (BMArm star, SpiderArm rose, FASTKIT helix) and the hardware stack
against the emulated arm in lock-step (status and command frames, the emulator's physics).

    python scripts/warm_kernels.py [--out DIR]

Outputs go to a temporary folder (``--out`` keeps them). Prints the wall time of each run.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from drake_cable.cli import main

RUNS = [
    ["run", "bmarm_star", "--duration", "0.2"],
    ["run", "spiderarm_rose", "--duration", "0.2"],
    ["run", "fastkit_helix", "--duration", "0.2"],
    ["run", "bmarm_helix_hardware", "--emulate", "--lockstep", "--duration", "0.2"],
]


def warm(out: Path) -> None:
    for argv in RUNS:
        start = time.perf_counter()
        code = main([*argv, "--out", str(out / argv[1]), "--no-progress", "--no-animation"])
        if code != 0:
            raise SystemExit(f"warm_kernels: {' '.join(argv)} exited with {code}")
        print(f"warm_kernels: {' '.join(argv)}: {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="keep the runs' outputs here")
    args = parser.parse_args()
    if args.out:
        warm(args.out)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            warm(Path(tmp))
