"""The ``drake-cable`` argument parser: every subcommand's arguments, their types (numbers
checked by :mod:`drake_cable.cli_errors`'s types) and help. Errors are one line
(:class:`~drake_cable.cli_errors.OneLineParser`)."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from drake_cable.cli_errors import OneLineParser, finite_number, positive_count, positive_number
from drake_cable.first_run import TRAJECTORIES

__all__ = ["build_parser"]


def build_parser(
    commands: dict[str, Callable[[argparse.Namespace], int]], description: str
) -> argparse.ArgumentParser:
    """The ``drake-cable`` parser; ``commands``: the function of each subcommand (``"import caspr"``
    for ``import``'s ``caspr``), called with the parsed arguments."""
    parser = OneLineParser(prog="drake-cable", description=description)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("describe", help="print a robot's dimensions, cable lengths and tip position")
    p.add_argument("robot", help="bundled robot name (bmarm, spiderarm, fastkit_planar) or model file")
    p.add_argument(
        "--q", type=finite_number, nargs="+", help="joint positions (model order); default q_initial"
    )
    p.set_defaults(func=commands["describe"])

    p = sub.add_parser("show", help="draw a robot at a pose: a PNG picture and a self-contained HTML scene")
    p.add_argument("robot", help="bundled robot name (bmarm, spiderarm, fastkit_planar) or model file")
    p.add_argument(
        "--q", type=finite_number, nargs="+", help="joint positions (model order); default q_initial"
    )
    p.add_argument("--out", required=True, help="output directory (gets ROBOT.png and ROBOT.html)")
    p.add_argument("--no-html", action="store_true", help="write only the PNG")
    p.set_defaults(func=commands["show"])

    p = sub.add_parser(
        "compile",
        help="compile every numba kernel into its on-disk cache, ahead of the first run (part of the install)",
    )
    p.set_defaults(func=commands["compile"])

    p = sub.add_parser("run", help="simulate a scenario headless and write summary, trace and plots")
    p.add_argument("scenario", help="scenario file, or the name of a shipped scenario (e.g. bmarm_star)")
    p.add_argument("--out", help="output directory (default runs/<scenario name>)")
    p.add_argument("--duration", type=positive_number, help="override the run duration [s]")
    _add_set_option(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_animation_option(p)
    link = p.add_mutually_exclusive_group()
    link.add_argument(
        "--serial-port", metavar="PATH", help="hardware scenarios: talk to the arm over this serial device"
    )
    link.add_argument(
        "--emulate",
        action="store_true",
        help="hardware scenarios: play the arm with the emulator in a child process (serial over a pty)",
    )
    p.add_argument(
        "--lockstep",
        action="store_true",
        help="with --emulate: the arm's clock follows the loop (the same result on any machine), not the wall clock",
    )
    p.add_argument(
        "--lockstep-clock",
        metavar="SOCKET",
        help="with --serial-port: the lock-step clock socket printed by 'drake-cable emulate --lockstep'",
    )
    p.set_defaults(func=commands["run"])

    p = sub.add_parser("emulate", help="play the arm of a hardware scenario (serial pty or network LCM)")
    p.add_argument("scenario", help="scenario file or shipped scenario name (its robot, q_initial, hardware)")
    p.add_argument(
        "--transport",
        choices=["serial", "lcm"],
        default="serial",
        help="serial: a new pseudo-terminal (its path is printed first); lcm: the scenario's hardware.lcm.lcm_url",
    )
    p.add_argument(
        "--duration", type=positive_number, help="stop after this many seconds (default: until stopped)"
    )
    p.add_argument(
        "--lockstep",
        action="store_true",
        help="serve a lock-step clock (its socket path is printed) instead of running in real time",
    )
    p.set_defaults(func=commands["emulate"])

    p = sub.add_parser("ilc", help="iterative learning of theta over repeated runs (checkpointed)")
    p.add_argument("scenario", help="scenario file or shipped scenario name (with an ilc section)")
    p.add_argument("--out", help="output directory (default runs/<scenario name>)")
    p.add_argument("--resume", action="store_true", help="continue the run found in --out")
    p.add_argument("--executor", choices=["serial", "process", "dask"], help="how rollouts run")
    p.add_argument("--workers", type=positive_count, help="worker processes (process, dask)")
    p.add_argument(
        "--scheduler", help="dask: an existing scheduler address (default: a private local cluster)"
    )
    p.add_argument(
        "--iterations", type=positive_count, help="override the optimiser's iterations (quick runs)"
    )
    p.add_argument("--duration", type=positive_number, help="override the trajectory run duration [s]")
    _add_set_option(p)
    p.add_argument("--no-progress", action="store_true")
    _add_animation_option(p, "rollout_best/animation.html")
    p.set_defaults(func=commands["ilc"])

    p = sub.add_parser("study", help="the Table IV robustness study (noisy feedback, before/after ILC)")
    p.add_argument("study", help="study file, e.g. diagrams/table4.yaml")
    p.add_argument("--out", required=True, help="output directory (cases resume from it)")
    p.add_argument("--quick", action="store_true", help="shortened runs and one ILC iteration (CI)")
    p.add_argument("--executor", choices=["serial", "process", "dask"])
    p.add_argument("--workers", type=positive_count)
    p.add_argument("--scheduler", help="dask: an existing scheduler address")
    _add_set_option(p, "of every case's scenario")
    p.add_argument("--no-progress", action="store_true")
    _add_animation_option(p, "each case's rollout_best/animation.html")
    p.set_defaults(func=commands["study"])

    p = sub.add_parser("bench", help="benchmarks (medians and p99s)")
    p.add_argument(
        "what", choices=["model", "controller", "ilc", "executors", "hardware", "growth", "integration"]
    )
    p.add_argument(
        "--repeats",
        type=positive_count,
        help="calls (model, default 2000), runs (controller, growth: default 3, hardware: default 1) or rollouts "
        "(ilc, executors: default 8)",
    )
    p.add_argument(
        "--duration",
        type=positive_number,
        help="controller, ilc, executors, hardware, integration: shorten the runs; growth: each run's length "
        "(default 2) [s]",
    )
    p.add_argument(
        "--scenario",
        help="executors: a scenario with an ilc section (default spiderarm_rose_ilc); integration: one "
        "scenario (default: the three of bench controller)",
    )
    p.add_argument(
        "--scheduler", help="executors: Dask on an existing scheduler (default: a private local cluster)"
    )
    p.add_argument(
        "--helix-10s", action="store_true", help="hardware: the 10 s helix of bmarm_helix_ilc's pace"
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="growth: two sizes per sweep; integration: the scenarios' own scheme only (smoke runs)",
    )
    p.add_argument(
        "--avoidance",
        action="store_true",
        help="growth: the joint-limit and link-link interference terms on as well",
    )
    p.add_argument(
        "--baseline",
        help="ilc: a checkout of another version (e.g. commit 74e712c) with its own .venv, timed side by side",
    )
    p.set_defaults(func=commands["bench"])

    p = sub.add_parser(
        "try", help="a first run on any model: a small trajectory, untuned settings, the scenario file"
    )
    p.add_argument("model", help="bundled robot name or model file (e.g. one written by `import caspr`)")
    p.add_argument(
        "--trajectory", choices=TRAJECTORIES, default="helix", help="the shape (default helix; circle)"
    )
    p.add_argument("--duration", type=float, default=10.0, help="the trajectory's duration [s] (default 10)")
    p.add_argument(
        "--rate", type=float, default=100.0, help="the control rate [Hz] (default 100, bmarm_star's)"
    )
    p.add_argument("--out", required=True, help="output directory (gets scenario.yaml and the run's files)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_animation_option(p)
    p.set_defaults(func=commands["try"])

    _add_import_parser(sub, commands)
    return parser


def _add_import_parser(sub, commands) -> None:
    p = sub.add_parser("import", help="convert a robot model of another tool into a model file")
    kinds = p.add_subparsers(dest="source", required=True)
    c = kinds.add_parser(
        "caspr", help="a CASPR model folder (*_bodies.xml, *_cables.xml, *_operational_spaces.xml)"
    )
    c.add_argument("folder", help="the CASPR model folder")
    c.add_argument("--cable-set", help="the cable_set id to import (default: the file's default_cable_set)")
    c.add_argument(
        "--op-set", help="the operational_set id (default: the file's default, else the importer's rule)"
    )
    c.add_argument("--out", required=True, help="the model file to write (YAML)")
    c.set_defaults(func=commands["import caspr"])


def _add_set_option(p, what: str = "of the scenario") -> None:
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help=f"override a setting {what} (dotted key, YAML value), e.g. --set theta.beta=0.01 "
        "--set controller.avoidance_form=caspr; repeatable",
    )


def _add_animation_option(p, what: str = "animation.html") -> None:
    p.add_argument("--no-animation", action="store_true", help=f"do not write {what} (the run played back)")
