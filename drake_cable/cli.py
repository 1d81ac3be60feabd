"""The ``drake-cable`` command line (errors: :mod:`drake_cable.cli_errors`: one line, never a
traceback)."""

from __future__ import annotations

import argparse
import contextlib
import io
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from drake_cable import bench, cli_parser
from drake_cable.cli_errors import (
    UsageError,
    print_error,
    run_guarded,
)
from drake_cable.closed_loop import build_closed_loop
from drake_cable.emulator.arm import ArmEmulator
from drake_cable.emulator.lockstep import clock_client, clock_listener, serve_clock
from drake_cable.errors import DrakeCableError
from drake_cable.first_run import TRACKING_GOAL, first_run
from drake_cable.hardware.links import open_transport
from drake_cable.hardware.transport import FdPort, SerialTransport, open_pty_pair
from drake_cable.learning.ilc import run_ilc
from drake_cable.model.caspr import import_caspr_folder
from drake_cable.model.robot import load_robot
from drake_cable.output_set import check_writable_folder
from drake_cable.outputs import prepare_run_folder, write_run
from drake_cable.realtime import elevate, restore
from drake_cable.run_loop import simulate
from drake_cable.runner import run_scenario, run_with_emulator
from drake_cable.scenario import apply_overrides, load_scenario
from drake_cable.study import run_study
from drake_cable.visualization.media import pose_of, show_robot


def _cmd_describe(args) -> int:

    robot = load_robot(args.robot)
    q = pose_of(robot, args.q)
    np.set_printoptions(precision=5, suppress=True, linewidth=110)
    print(f"robot: {robot.name}  ({robot.spec.source})")
    print(f"  n = {robot.n} joints, m = {robot.m} cables, p = {robot.p} direct actuators, r = {robot.r}")
    print(f"  coordinates: {', '.join(robot.coordinate_names)}")
    print(f"  q = {q}")
    print("  cable lengths [m]:")
    for name, length in zip(robot.cable_names, robot.cable_lengths(q)):
        print(f"    {name:>6}: {length:.4f}")
    x = robot.operational_coordinates(q)
    label = f"operational coordinates [m, rad] ({', '.join(robot.operational_space.labels)})"
    print(f"  {label}: {x}")
    a_min, a_max = robot.actuation_bounds()
    print(f"  tension bounds [N]: {a_min[: robot.m]} .. {a_max[: robot.m]}")
    if robot.p:
        names = [robot.coordinate_names[i] for i in robot.actuated_coordinates]
        print(f"  directly actuated: {', '.join(names)}")
    return 0


def _cmd_bench(args) -> int:

    if args.what == "model":
        repeats = args.repeats or 2000
        rows = bench.bench_model(repeats=repeats)
        print(
            bench.format_table(
                rows,
                f"model terms per control tick, cable force system ({repeats} calls, random states), one 1 ms RK2 plant step (static hold)",
            )
        )
        return 0
    if args.what == "ilc" and args.baseline:
        rollouts = args.repeats or 8
        rows = bench.bench_ilc_against(
            Path(args.baseline), "spiderarm_rose_ilc", rollouts=rollouts, passes=3, duration=args.duration
        )
        print(
            bench.format_table(
                rows,
                f"ILC rollouts of spiderarm_rose_ilc per worker (serial), this code against {args.baseline}: "
                f"the same {rollouts} thetas, 3 alternated passes each",
                "",
            )
        )
        return 0
    if args.what == "ilc":
        rollouts = args.repeats or 8
        rows = bench.bench_ilc(
            "spiderarm_rose_ilc", rollouts=rollouts, workers=(1, 2), duration=args.duration
        )
        print(bench.format_table(rows, f"ILC rollouts of spiderarm_rose_ilc, the same {rollouts} thetas", ""))
        return 0
    if args.what == "executors":
        rollouts = args.repeats or 8
        name = args.scenario or "spiderarm_rose_ilc"
        rows = bench.bench_executors(
            name, rollouts=rollouts, workers=(1, 2), duration=args.duration, address=args.scheduler
        )
        where = f"Dask at {args.scheduler}" if args.scheduler else "Dask: a local cluster on 127.0.0.1"
        title = (
            f"ILC executors on {name}: the same {rollouts} thetas, 3 timed passes each ({where}); "
            f"loop-speed figure {bench.loop_speed_figure():.2f} s"
        )
        print(bench.format_table(rows, title, "ms"))
        return 0
    if args.what == "hardware":
        repeats = args.repeats or 1
        rows = bench.bench_hardware(repeats=repeats, duration=args.duration, helix_10s=args.helix_10s)
        print(
            bench.format_table(
                rows,
                f"hardware loop in real time, emulated arm in a child process over a pty ({repeats} run(s)); "
                f"loop-speed figure {bench.loop_speed_figure():.2f} s",
                "ms",
            )
        )
        return 0
    if args.what == "growth":
        repeats, duration = args.repeats or 3, args.duration or 2.0
        loop_before = bench.loop_speed_figure()
        sweeps = bench.QUICK_SWEEPS if args.quick else None
        rows = bench.bench_growth(repeats=repeats, duration=duration, sweeps=sweeps, avoidance=args.avoidance)
        terms = "manipulability, null-space" + (
            ", joint limits, link-link interference" if args.avoidance else ""
        )
        title = (
            f"tick p50 minus QP-solve p50 (d) on generated chains, {duration:g} s helix, {repeats} run(s) each "
            f"(terms: {terms}); loop-speed figure {loop_before:.2f} s before, {bench.loop_speed_figure():.2f} s after"
        )
        print(bench.format_growth(bench.summarize_growth(rows), title))
        return 0
    if args.what == "integration":
        schemes = bench.DEFAULT_SCHEMES[:1] if args.quick else bench.DEFAULT_SCHEMES
        names = [args.scenario] if args.scenario else None
        rows = bench.bench_integration(names, schemes, duration=args.duration)
        title = (
            "integration error of the closed loop against RK3 at 0.25 ms (fixed steps), tick by tick; "
            f"loop-speed figure {bench.loop_speed_figure():.2f} s"
        )
        print(bench.format_table(rows, title, ""))
        return 0
    if args.what == "controller":
        repeats = args.repeats or 3
        loop_before = bench.loop_speed_figure()
        rows = bench.bench_controller(repeats=repeats, duration=args.duration)
        loop_after = bench.loop_speed_figure()
        print(
            bench.format_table(
                rows, f"reactive controller, all avoidance terms on ({repeats} run(s) each)", "ms"
            )
        )
        print()
        print(
            bench.format_table(
                bench.summarize_controller(rows),
                f"ranges over the runs: tick and floor (one daqp solve + one Drake M, C, G update) "
                f"replayed in one loop on each run's states; rollout and bare plant; the rollout's rest: "
                f"cables (plant + cable system replayed − bare plant), ticks (the run's tick times), "
                f"rest (controller system, events, loggers, run loop, trace); loop-speed "
                f"figure {loop_before:.2f} s before, {loop_after:.2f} s after",
                "",
            )
        )
        return 0
    raise DrakeCableError(f"unknown benchmark {args.what!r}")


def _print_summary(summary: dict) -> None:
    status = (
        "success"
        if summary["success"]
        else f"FAILED at t = {summary['failure_time']:.3f} s: {summary['failure_reason']}"
    )
    print(f"{summary['scenario']} ({summary['robot']}): {status}")
    if summary.get("rmse"):
        rmse = ", ".join(f"{k} {v:.3g}" for k, v in summary["rmse"].items())
        print(f"  RMSE: {rmse}")
        if summary.get("max_tracking_error") is not None:
            print(f"  max tracking error: {summary['max_tracking_error']:.4g} m")
        if summary.get("max_orientation_error") is not None:
            print(f"  max orientation error: {summary['max_orientation_error']:.4g} rad")
        print(f"  mean cable force norm: {summary['mean_cable_force_norm']:.4g} N")
        if summary.get("mean_direct_actuation_norm") is not None:
            print(f"  mean direct actuation norm: {summary['mean_direct_actuation_norm']:.4g}")
        t = summary["controller_time_ms"]
        print(f"  controller tick: p50 {t['p50']:.3f} ms, p99 {t['p99']:.3f} ms, max {t['max']:.3f} ms")
        if summary.get("min_manipulability") is not None:
            print(f"  min K(q): {summary['min_manipulability']:.4g}")
        if summary.get("min_cable_link_distance") is not None:
            print(f"  min cable-link distance: {summary['min_cable_link_distance']:.4g} m")
    lt = summary.get("loop_timing_ms")
    if lt:  # hardware mode

        def ms(key):
            return "n/a" if lt.get(key) is None else f"{lt[key]:.2f}"

        print(
            f"  loop [ms]: tick p50 {ms('tick_p50')} p99 {ms('tick_p99')}, step p50 {ms('step_p50')}, "
            f"period jitter p99 {ms('period_jitter_p99')}, latency p50 {ms('latency_p50')} p99 {ms('latency_p99')}"
        )
        share = "n/a" if lt.get("cpu_share") is None else f"{lt['cpu_share'] * 100:.0f} %"
        print(
            f"  loop: {lt['clock']}, deadline misses {lt['deadline_misses']} of {lt['commands_sent']}, "
            f"CPU {share}, priority {summary.get('loop_priority', 'n/a')}"
        )
        print(
            f"  link: {lt['commands_sent']} commands, frames rejected {summary['frames_rejected']}, "
            f"statuses rejected {summary['statuses_rejected']}, hold commands {summary['hold_commands']}"
        )
        em = summary.get("emulator")
        if em:
            print(
                f"  emulated arm ({em['where']}): {em['statuses_sent']} statuses "
                f"({em['status_rate_hz']:.0f} Hz), {em['commands_applied']} commands applied"
            )
    rtf = summary.get("real_time_factor")
    print(f"  wall time {summary['wall_time_s']:.2f} s ({rtf or 0:.1f}x real time)")


def _cmd_run(args) -> int:

    scenario = apply_overrides(load_scenario(args.scenario), args.set)
    if args.duration is not None:
        scenario.duration = args.duration
        scenario.check(f"{scenario.name} with --duration {args.duration:g}")
    if (args.serial_port or args.emulate) and scenario.mode != "hardware":
        option = "--serial-port" if args.serial_port else "--emulate"
        raise DrakeCableError(
            f"{option}: {scenario.name} is a {scenario.mode} scenario; it needs mode: hardware "
            "(e.g. bmarm_helix_hardware)"
        )
    if args.serial_port:
        scenario.hardware.transport = "serial"
        scenario.hardware.serial_port = args.serial_port
    if args.lockstep and not args.emulate:
        raise DrakeCableError(
            "--lockstep: goes with --emulate (use --lockstep-clock SOCKET with --serial-port)"
        )
    if args.lockstep_clock and not args.serial_port:
        raise DrakeCableError("--lockstep-clock: goes with --serial-port (the emulator's pty)")
    out = Path(args.out) if args.out else Path("runs") / scenario.name
    args.out = str(out)  # an internal error's log goes there
    prepare_run_folder(out)  # before anything runs
    progress = not args.no_progress and sys.stderr.isatty()
    if args.emulate:
        clock = "lock-step" if args.lockstep else "real time"
        print(f"{scenario.name}: emulated arm in a child process over a pty ({clock})", flush=True)
        result, _ = run_with_emulator(
            scenario,
            out,
            via="serial",
            lockstep=args.lockstep,
            progress=progress,
            announce=lambda line: print(line, flush=True),
            animation=not args.no_animation,
        )
    elif args.lockstep_clock:
        try:
            clock = clock_client(args.lockstep_clock)
        except (OSError, FileNotFoundError) as exc:
            raise DrakeCableError(f"--lockstep-clock: {exc}") from None
        built = build_closed_loop(scenario, clock=clock)
        try:
            result = simulate(built, progress=progress)
        finally:
            built.close()
        write_run(result, out, scenario, built.robot, animation=not args.no_animation)
    else:
        result = run_scenario(scenario, out_dir=out, progress=progress, animation=not args.no_animation)
    _print_summary(result.summary)
    animation = "" if args.no_animation else ", animation.html"
    print(f"  outputs: {out}/ (summary.json, trace.npz, *.png{animation})")
    if (result.summary.get("failure_reason") or "").startswith("interrupted"):
        return 130
    return 0 if result.success else 1


def _cmd_emulate(args) -> int:

    scenario = load_scenario(args.scenario)
    if scenario.mode != "hardware":
        raise DrakeCableError(
            f"{scenario.name} is a {scenario.mode} scenario: the emulator plays the arm of a scenario "
            "with mode: hardware (e.g. bmarm_helix_hardware)"
        )
    hw = scenario.hardware
    if args.transport == "serial":
        master, path = open_pty_pair()
        transport = SerialTransport(FdPort(master, write_timeout=0.002), "arm")
        banner = f"serial: {path}"
    else:
        if hw.lcm.lcm_url.startswith("memq"):
            raise DrakeCableError(
                f"emulate --transport lcm: {scenario.name}'s hardware.lcm.lcm_url is {hw.lcm.lcm_url!r}, which only "
                "works inside one process; set hardware.lcm.lcm_url to a network URL (e.g. "
                "udpm://239.255.76.67:7667?ttl=0), use --transport serial, or run the scenario with "
                "'drake-cable run SCENARIO --emulate' (an emulator in a child process)"
            )
        transport = open_transport(hw, "arm")
        banner = f"lcm: {hw.lcm.lcm_url} (commands {hw.command_channel}, status {hw.status_channel})"
    emulator = ArmEmulator.from_scenario(scenario, transport, owns_transport=True)
    listener = None
    if args.lockstep:
        listener, socket_path = clock_listener()
        banner += f"\nlockstep: {socket_path}"
    print(banner, flush=True)
    clock = (
        "lock-step (run ... --lockstep-clock SOCKET)"
        if args.lockstep
        else f"status at {hw.emulator.status_rate_hz:g} Hz"
    )
    print(
        f"emulating {emulator.robot.name} at q = {emulator.q_initial.tolist()}, {clock}; Ctrl-C or SIGTERM stops",
        file=sys.stderr,
        flush=True,
    )
    # Both signals stop the emulator, also when SIGINT was ignored at start (a background job).
    handlers = {
        sig: signal.signal(sig, lambda *_: emulator.stop(timeout=0))
        for sig in (signal.SIGINT, signal.SIGTERM)
    }
    priority = elevate()
    try:
        if listener is not None:
            connection = listener.accept()  # one controller; a signal interrupts the wait
            serve_clock(emulator, connection)
        else:
            emulator.serve(duration=args.duration)
    except (KeyboardInterrupt, OSError):
        pass
    finally:
        restore(priority)
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        emulator.close()
        if listener is not None:
            listener.close()
    st = emulator.stats
    st.finish()
    print(
        f"emulator stopped: {st.statuses_sent} statuses sent ({st.status_rate_hz:.0f} Hz), "
        f"{st.commands_applied} commands applied, {st.commands_rejected} rejected, "
        f"max stretch {st.max_stretch * 1e3:.2f} mm ({priority.policy})",
        file=sys.stderr,
    )
    return 0


def _cmd_ilc(args) -> int:

    scenario = apply_overrides(load_scenario(args.scenario), args.set)
    if args.duration is not None:
        scenario.duration = args.duration
    if args.iterations is not None:
        scenario.ilc.pattern_search.iterations = args.iterations
        scenario.ilc.particle_swarm.iterations = args.iterations
        scenario.ilc.pre_iterations = min(scenario.ilc.pre_iterations, args.iterations)
    scenario.check(f"{scenario.name} with the command line's options")
    if args.scheduler and (args.executor or scenario.ilc.executor) != "dask":
        raise DrakeCableError("--scheduler: goes with --executor dask")
    out = Path(args.out) if args.out else Path("runs") / f"{scenario.name}"
    args.out = str(out)
    result = run_ilc(
        scenario,
        out,
        resume=args.resume,
        executor=args.executor,
        workers=args.workers,
        address=args.scheduler,
        progress=not args.no_progress and sys.stderr.isatty(),
        animation=not args.no_animation,
    )
    r = result.report
    word = "resumed and finished" if result.resumed else "finished"
    print(f"ILC {r['scenario']} {word}: {r['total_rollouts']} rollouts in {r['wall_time_s']:.1f} s")
    print(f"  P(theta0) = {r['P_theta0']}, best P = {r['best_P']} (reduction {r['P_reduction']})")
    print(f"  best theta = {[round(x, 4) for x in r['best_theta']]}")
    print(f"  outputs: {out}/ (ilc.json, history.csv, rollout_theta0/, rollout_best/, *.png)")
    return 0


def _cmd_study(args) -> int:

    if args.scheduler and args.executor != "dask":
        raise DrakeCableError("--scheduler: goes with --executor dask")
    rows = run_study(
        args.study,
        args.out,
        quick=args.quick,
        executor=args.executor,
        workers=args.workers,
        address=args.scheduler,
        progress=not args.no_progress and sys.stderr.isatty(),
        overrides=args.set,
        animation=not args.no_animation,
    )
    for row in rows:
        b, a = row["before"]["status"], row["after"]["status"]
        print(f"  {row['robot']:>9} {row['trajectory']:<20} before: {b:<18} after: {a}")
    print(f"study written: {args.out}/table4.md, {args.out}/table4.csv")
    return 0


def _cmd_try(args) -> int:
    run = first_run(
        args.model,
        args.out,
        shape=args.trajectory,
        duration=args.duration,
        rate_hz=args.rate,
        animation=not args.no_animation,
        progress=not args.no_progress and sys.stderr.isatty(),
    )
    _print_summary(run.result.summary)
    plan = run.plan
    for note in plan.notes:
        if "may diverge" in note:
            print(f"  note: {note}")
    print(
        f"  trajectory: {plan.section['shape']}, size {plan.size:.4g} (5 % of the estimated static workspace); "
        f"the run fails beyond {TRACKING_GOAL:.0%} of it"
    )
    animation = "" if args.no_animation else ", animation.html"
    print(f"  outputs: {args.out}/ (summary.json, trace.npz, *.png{animation})")
    print(f"  scenario: {run.scenario_file} (edit it, then: drake-cable run {run.scenario_file} --out DIR)")
    return 0 if run.result.success else 1


def _cmd_import_caspr(args) -> int:
    out = Path(args.out)
    if out.is_dir():
        raise DrakeCableError(
            f"--out {out}: is a folder; name the model file to write (e.g. {out}/robot.yaml)"
        )
    check_writable_folder(out.parent, f"--out {out}: the folder", create=False)
    report = import_caspr_folder(args.folder, args.out, cable_set=args.cable_set, op_set=args.op_set)
    robot = report.robot
    op = f"op set {report.operational_set}" if report.operational_set else "op space by the importer's rule"
    print(f"{report.out}: CASPR model {report.name}, cable set {report.cable_set}, {op}")
    print(
        f"  n = {robot.n}, m = {robot.m}, p = {robot.p}, r = {robot.r}; {len(report.choices)} choices in the header"
    )
    return 0


def _cmd_show(args) -> int:

    robot = load_robot(args.robot)
    q = pose_of(robot, args.q)
    check_writable_folder(args.out)
    for path in show_robot(robot, args.out, q, html=not args.no_html):
        print(path)
    return 0


#: Short runs that between them reach every numba kernel family (``drake-cable compile``): the
#: reactive tick with and without interference avoidance and swivel pulleys, and the hardware
#: stack against the emulated arm in lock-step (status and command frames, the emulator's physics).
COMPILE_RUNS = [
    ["run", "bmarm_star", "--duration", "0.2"],
    ["run", "spiderarm_rose", "--duration", "0.2"],
    ["run", "fastkit_helix", "--duration", "0.2"],
    ["run", "bmarm_helix_hardware", "--emulate", "--lockstep", "--duration", "0.2"],
]


def _cmd_compile(args) -> int:
    """Compile every numba kernel into numba's on-disk cache ahead of the first real run: the
    first process that runs a kernel compiles it (tens of seconds for the whole tick), every
    later one loads it. Runs :data:`COMPILE_RUNS` into a temporary folder, one line each."""
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for i, argv in enumerate(COMPILE_RUNS, 1):
            print(f"compile [{i}/{len(COMPILE_RUNS)}] {argv[1]} ...", end="", flush=True)
            t0 = time.perf_counter()
            run_args = build_parser().parse_args(
                [*argv, "--out", f"{tmp}/{i}", "--no-progress", "--no-animation"]
            )
            output = io.StringIO()
            with contextlib.redirect_stdout(output):
                code = run_args.func(run_args)
            if code != 0:
                print(output.getvalue())
                raise DrakeCableError(f"compile: `drake-cable {' '.join(argv)}` exited with {code}")
            print(f" {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"compiled: every kernel family is in numba's cache ({time.perf_counter() - start:.1f} s)")
    return 0


#: The function of each subcommand (``import caspr``: of ``import``'s ``caspr``).
COMMANDS = {
    "compile": _cmd_compile,
    "describe": _cmd_describe,
    "show": _cmd_show,
    "run": _cmd_run,
    "emulate": _cmd_emulate,
    "ilc": _cmd_ilc,
    "study": _cmd_study,
    "bench": _cmd_bench,
    "try": _cmd_try,
    "import caspr": _cmd_import_caspr,
}


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand (:mod:`drake_cable.cli_parser`), bound to the commands here."""
    return cli_parser.build_parser(COMMANDS, __doc__.split("\n\n")[0])


def _terminate(signum, frame):
    """SIGTERM ends a command like Ctrl-C: runs record the failure "interrupted (SIGTERM)",
    send their final hold command, stop their emulated arm and write their outputs."""
    raise KeyboardInterrupt("SIGTERM")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        return print_error(str(exc), f"{exc.prog} --help lists the arguments", exc.prog)
    except SystemExit as exc:  # --help
        return exc.code if isinstance(exc.code, int) else 0
    previous = None
    if threading.current_thread() is threading.main_thread() and args.command != "emulate":
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return run_guarded(args.func, args)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
