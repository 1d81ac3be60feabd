"""The ``drake-cable`` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from drake_cable.errors import DrakeCableError


def _cmd_describe(args) -> int:
    from drake_cable.model.robot import load_robot

    robot = load_robot(args.robot)
    q = robot.q_initial if args.q is None else np.array(args.q, dtype=float)
    np.set_printoptions(precision=5, suppress=True, linewidth=110)
    space = robot.spec.operational_space
    print(f"robot: {robot.name}  ({robot.spec.source})")
    print(f"  n = {robot.n} joints, m = {robot.m} cables, p = {robot.p} direct actuators, r = {robot.r}")
    print(f"  coordinates: {', '.join(robot.coordinate_names)}")
    print(f"  q = {q}")
    print("  cable lengths [m]:")
    for name, length in zip(robot.cable_names, robot.cable_lengths(q)):
        print(f"    {name:>6}: {length:.4f}")
    x = robot.operational_coordinates(q)
    label = (
        "tip pose [m, rad] (x, y, z, roll, pitch, yaw)"
        if space.type == "pose"
        else f"tip position [m] ({space.axes})"
    )
    print(f"  {label}: {x}")
    a_min, a_max = robot.actuation_bounds()
    print(f"  tension bounds [N]: {a_min[: robot.m]} .. {a_max[: robot.m]}")
    if robot.p:
        names = [robot.coordinate_names[i] for i in robot.actuated_coordinates]
        print(f"  directly actuated: {', '.join(names)}")
    return 0


def _cmd_bench(args) -> int:
    from drake_cable import bench

    if args.what == "model":
        rows = bench.bench_model(repeats=args.repeats)
        print(bench.format_table(rows, f"model terms per control tick ({args.repeats} calls, random states)"))
        return 0
    raise DrakeCableError(f"unknown benchmark {args.what!r}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="drake-cable", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("describe", help="print a robot's dimensions, cable lengths and tip position")
    p.add_argument("robot", help="bundled robot name (bmarm, spiderarm, fastkit_planar) or model file")
    p.add_argument("--q", type=float, nargs="+", help="joint positions (model order); default q_initial")
    p.set_defaults(func=_cmd_describe)

    p = sub.add_parser("bench", help="benchmarks (medians and p99s)")
    p.add_argument("what", choices=["model"])
    p.add_argument("--repeats", type=int, default=2000)
    p.set_defaults(func=_cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except DrakeCableError as exc:
        print(f"drake-cable: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drake-cable: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
