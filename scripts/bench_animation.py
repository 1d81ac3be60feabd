"""What the run animation costs (docs/performance.md, "Run animation").

    python scripts/bench_animation.py [--repeats 5] [--only NAME ...] [--hardware] [--meshcat]

For every shipped scenario: ``drake-cable run NAME`` as a whole process, alternately with and
without ``--no-animation`` (``--repeats`` of each; the order flips every pair): the medians and
the median of the differences within pairs (adjacent runs drift less on a shared machine). Then,
in this process on that run's trace, ``write_run`` (summary, trace, plots) alternately with and
without the animation (medians, median paired difference), ``write_run_animation`` alone, and
the size of animation.html. ``--hardware`` adds ``bmarm_helix_hardware
--emulate`` (real time: 20 s per run). ``--meshcat`` also times the same frames recorded with
Drake's Meshcat (links and cables as cylinders, points as spheres; server on 127.0.0.1) and
exported with ``StaticHtml()``, the alternative this project did not take.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SCENARIOS = [
    "bmarm_star",
    "bmarm_star_twisted",
    "bmarm_star_twisted_avoid",
    "spiderarm_rose",
    "fastkit_helix",
    "spiderarm_rose_ilc",
    "bmarm_helix_ilc",
]
HARDWARE = "bmarm_helix_hardware"


def cli_wall(drake_cable: str, name: str, out: Path, animation: bool) -> float:
    cmd = [drake_cable, "run", name, "--out", str(out), "--no-progress"]
    cmd += ["--emulate"] if name == HARDWARE else []
    cmd += [] if animation else ["--no-animation"]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stdout}\n{done.stderr}")
    if animation != (out / "animation.html").is_file():
        sys.exit(f"{name}: animation.html {'missing' if animation else 'written with --no-animation'}")
    return wall


def in_process(name: str, run_dir: Path, repeats: int) -> tuple[float, float, float, float]:
    """On the trace of ``run_dir``, in this process: medians of ``write_run`` (summary, trace,
    plots) without and with the animation, alternated, the median of their paired differences,
    and the median time of ``write_run_animation`` alone [s]."""
    import drake_cable as dc
    from drake_cable.runner import RunResult, write_run
    from drake_cable.scenario import load_scenario
    from drake_cable.visualization.media import write_run_animation

    scenario = load_scenario(name)
    robot = dc.load_robot(scenario.robot_path())
    data = np.load(run_dir / "trace.npz")
    summary = json.loads((run_dir / "summary.json").read_text())
    summary.pop("settings", None)
    result = RunResult(summary, {k: data[k] for k in data.files})
    walls = {True: [], False: []}
    alone = []
    with tempfile.TemporaryDirectory() as tmp:
        write_run(result, Path(tmp) / "warm", scenario, robot)  # a fresh robot loads its kernels
        for k in range(repeats):
            for animation in (k % 2 == 0, k % 2 != 0):
                t0 = time.perf_counter()
                write_run(result, Path(tmp) / str(animation), scenario, robot, animation=animation)
                walls[animation].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            write_run_animation(result, robot, tmp)
            alone.append(time.perf_counter() - t0)
    extra = statistics.median(a - b for a, b in zip(walls[True], walls[False]))
    return statistics.median(walls[False]), statistics.median(walls[True]), extra, statistics.median(alone)


def meshcat_equivalent(name: str, run_dir: Path) -> tuple[float, int]:
    """Seconds and bytes to record the animation's frames in Meshcat and export StaticHtml()."""
    from pydrake.geometry import Cylinder, Meshcat, MeshcatParams, Rgba, Sphere
    from pydrake.math import RigidTransform, RotationMatrix

    import drake_cable as dc
    from drake_cable.scenario import load_scenario
    from drake_cable.visualization.run_frames import run_frames
    from drake_cable.visualization.scene import robot_layout

    robot = dc.load_robot(load_scenario(name).robot_path())
    data = np.load(run_dir / "trace.npz")
    trace = {k: data[k] for k in data.files}
    layout = robot_layout(robot)
    frames = run_frames(robot, layout, trace, {"success": True})
    g = frames.geometry
    t0 = time.perf_counter()
    params = MeshcatParams()
    params.host = "127.0.0.1"
    meshcat = Meshcat(params)
    segments = {"cable": g.cable_segments, "link": g.link_segments, "skeleton": g.skeleton}
    for kind, seg in segments.items():
        for i in range(seg.shape[1]):
            meshcat.SetObject(f"/{kind}/{i}", Cylinder(0.005, 1.0), Rgba(0.2, 0.3, 0.3, 1))
    for i in range(g.joint_points.shape[1]):
        meshcat.SetObject(f"/joint/{i}", Sphere(0.01), Rgba(1, 0.7, 0, 1))
    animation = meshcat.StartRecording(frames_per_second=30.0, set_visualizations_while_recording=False)
    z = np.array([0.0, 0.0, 1.0])
    for f, t in enumerate(frames.t):
        for kind, seg in segments.items():
            for i in range(seg.shape[1]):
                a, b = seg[f, i]
                d = b - a
                length = float(np.linalg.norm(d))
                R = RotationMatrix.MakeFromOneVector(d / length, 2) if length > 1e-9 else RotationMatrix()
                meshcat.SetTransform(f"/{kind}/{i}", RigidTransform(R, 0.5 * (a + b)), float(t))
                meshcat.SetProperty(f"/{kind}/{i}", "scale", [1.0, 1.0, max(length, 1e-6)], float(t))
        for i, p in enumerate(g.joint_points[f]):
            meshcat.SetTransform(f"/joint/{i}", RigidTransform(p + 0 * z), float(t))
    meshcat.StopRecording()
    meshcat.PublishRecording()
    html = meshcat.StaticHtml()
    wall = time.perf_counter() - t0
    del animation, meshcat  # closes the server
    return wall, len(html.encode())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--only", nargs="+")
    parser.add_argument("--hardware", action="store_true")
    parser.add_argument("--meshcat", action="store_true")
    parser.add_argument("--drake-cable", default=str(Path(sys.executable).with_name("drake-cable")))
    args = parser.parse_args()
    names = args.only or SCENARIOS + ([HARDWARE] if args.hardware else [])
    header = "| scenario | CLI off [s] | CLI on [s] | CLI extra | write_run off / on [s] | write_run extra | animation alone [ms] | animation.html [kB] |"
    header += " Meshcat [ms] | Meshcat file [kB] |" if args.meshcat else ""
    print(header)
    print("|---" * header.count(" |") + "|")
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            on_dir, off_dir = Path(tmp) / f"{name}_on", Path(tmp) / f"{name}_off"
            walls = {True: [], False: []}
            for k in range(args.repeats):
                for animation in (k % 2 == 0, k % 2 != 0):  # on-off, off-on, ...
                    out = on_dir if animation else off_dir
                    walls[animation].append(cli_wall(args.drake_cable, name, out, animation))
            on, off = statistics.median(walls[True]), statistics.median(walls[False])
            extra = statistics.median(a - b for a, b in zip(walls[True], walls[False]))  # adjacent runs
            w_off, w_on, w_extra, alone = in_process(name, on_dir, args.repeats)
            size = (on_dir / "animation.html").stat().st_size / 1e3
            row = (
                f"| `{name}` | {off:.2f} | {on:.2f} | {extra:+.2f} s ({100 * extra / off:+.1f} %) "
                f"| {w_off:.2f} / {w_on:.2f} | {1e3 * w_extra:+.0f} ms ({100 * w_extra / off:+.1f} %) "
                f"| {1e3 * alone:.0f} | {size:.0f} |"
            )
            if args.meshcat:
                mc_wall, mc_size = meshcat_equivalent(name, on_dir)
                row += f" {1e3 * mc_wall:.0f} | {mc_size / 1e3:.0f} |"
            print(row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
