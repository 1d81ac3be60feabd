"""The whole hardware loop in real time against the emulated arm: BMArm tracks the helix with the
paper's hardware gains over in-process LCM (memq://) and over a serial pseudo-terminal; losing the
arm trips the watchdog; Ctrl-C ends a run cleanly; corrupted frames are rejected and counted; the
CLI's ``emulate`` / ``run --serial-port`` pair works across processes.

No network: LCM only through one shared memq:// DrakeLcm, serial only through ptys.
"""

import json
import os
import re
import select
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from drake_cable.diagram import build_diagram
from drake_cable.hardware.station import emulated_arm, run_with_emulator
from drake_cable.runner import run_scenario, simulate, write_run
from drake_cable.scenario import load_scenario

PERIOD = 0.005
TIMING_KEYS = ("tick_p50", "tick_p99", "period_jitter_p99", "latency_p50", "latency_p99")


@pytest.fixture(autouse=True)
def _no_network_lcm(monkeypatch):
    monkeypatch.setenv("DRAKE_ALLOW_NETWORK", "0")


def helix(duration: float, watchdog_periods: int = 40):
    """The shipped BMArm hardware helix at the 10 s pace of bmarm_helix_ilc. The tracking tests allow 40 periods (200 ms) without a
    status: the test machine is shared and a thread may not get the CPU for tens of ms."""
    s = load_scenario("bmarm_helix_hardware")
    s.trajectory.duration = 10.0  # the ILC scenario's helix: more motion in the first seconds
    s.duration = duration
    s.hardware.watchdog_periods = watchdog_periods
    return s


def run_in_thread(target, timeout: float):
    """``target()`` in a thread, joined with ``timeout``: a hanging run fails the test."""
    out = {}

    def body():
        try:
            out["result"] = target()
        except BaseException as exc:  # noqa: BLE001 - re-raised below
            out["error"] = exc

    thread = threading.Thread(target=body, daemon=True)
    thread.start()
    thread.join(timeout)
    assert not thread.is_alive(), f"the run did not end within {timeout} s"
    if "error" in out:
        raise out["error"]
    return out["result"]


@pytest.mark.parametrize("via", ["lcm", "serial"])
def test_helix_tracks_against_the_emulated_arm(via, tmp_path):
    duration = 2.5
    s = helix(duration)
    with emulated_arm(s, via, start=False) as arm:
        built = build_diagram(s, transport=arm.transport)
        arm.emulator.start()
        result = simulate(built)
        time.sleep(0.02)  # let the arm apply the final hold
        arm.stop()
        built.close()
        q_true = arm.emulator.q
        stats = arm.emulator.stats
    write_run(result, tmp_path, s, built.robot)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"], summary["failure_reason"]
    assert summary["max_tracking_error"] < 0.05
    timing = summary["loop_timing_ms"]
    for key in TIMING_KEYS:
        assert timing[key] is not None and 0.0 <= timing[key] < 1000.0, key
    assert 0 < timing["latency_p50"] <= timing["latency_p99"]
    assert 0 < timing["tick_p50"] <= timing["tick_p99"]
    n = round(duration / PERIOD)
    assert timing["commands_sent"] == n
    assert timing["commands_acknowledged"] >= n - 10
    assert summary["frames_rejected"] == 0 and summary["statuses_rejected"] == 0
    assert summary["hold_commands"] == 1 and not summary["watchdog_tripped"]
    assert duration * 0.95 < summary["wall_time_s"] < duration * 1.6  # paced by the wall clock
    assert stats.commands_applied > n // 2 and stats.hold_commands == 1
    assert stats.max_stretch < 1e-2  # the cables stretch a few mm at most
    # The emulated arm really moved along the helix (not only the estimate).
    trace = np.load(tmp_path / "trace.npz")
    x_true = built.robot.operational_point(q_true)
    assert np.linalg.norm(trace["x_d"][-1] - trace["x_d"][0]) > 0.01
    assert np.linalg.norm(x_true - trace["x_d"][-1]) < 0.01
    assert trace["commanded_lengths"].shape == trace["measured_lengths"].shape == (n, 6)
    assert np.abs(trace["commanded_lengths"] - trace["measured_lengths"]).max() < 0.01
    assert (tmp_path / "tracking.png").stat().st_size > 1000


def when_sent(built, count: int, action, timeout: float = 30.0) -> threading.Thread:
    """Run ``action()`` in a thread once the loop has sent ``count`` commands (loop time
    count·T, whatever the start-up took: a first run may compile kernels); the thread records
    whether it fired in ``thread.fired``."""
    sends = built.hardware.timing.send_times

    def body():
        deadline = time.monotonic() + timeout
        while len(sends) < count and time.monotonic() < deadline:
            time.sleep(0.002)
        if len(sends) >= count:
            thread.fired = True
            action()

    thread = threading.Thread(target=body, daemon=True)
    thread.fired = False
    thread.start()
    return thread


@pytest.mark.parametrize("how", ["stop_lcm", "close_serial"])
def test_losing_the_arm_trips_the_watchdog(how):
    s = helix(4.0, watchdog_periods=10)
    via = "lcm" if how == "stop_lcm" else "serial"
    lost_at = 1.0  # loop time [s]
    with emulated_arm(s, via, start=False) as arm:
        built = build_diagram(s, transport=arm.transport)

        def lose():
            arm.emulator.stop()
            if how == "close_serial":  # as if the arm's process died: its end of the pty closes
                arm.emulator.transport.close()

        arm.emulator.start()
        trigger = when_sent(built, round(lost_at / PERIOD), lose)
        result = run_in_thread(lambda: simulate(built), timeout=40.0)
        built.close()
    summary = result.summary
    assert trigger.fired, "the loop never reached the time at which the arm is lost"
    assert not summary["success"]
    assert summary["failure_reason"].startswith("watchdog: no valid arm status for 10 control periods")
    assert summary["watchdog_tripped"] and summary["hold_commands"] >= 1
    assert lost_at - 0.1 < summary["failure_time"] < lost_at + 0.4
    assert summary["wall_time_s"] < lost_at + 2.0  # ended promptly, not at the scenario's 4 s
    if how == "close_serial":
        assert re.search(r"\((send|receive): \w+", summary["failure_reason"])  # the link error is named
    assert len(result.trace["t"]) == round(summary["failure_time"] / PERIOD) + 1


@pytest.fixture
def sigint_raises_keyboard_interrupt():
    """A process started in the background (e.g. CI under nohup) inherits SIGINT ignored, and
    Python then installs no KeyboardInterrupt handler: install it, as an interactive shell has it."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_holds_and_records_the_interruption(tmp_path, sigint_raises_keyboard_interrupt):
    s = helix(5.0)
    with emulated_arm(s, "lcm", start=False) as arm:
        built = build_diagram(s, transport=arm.transport)
        arm.emulator.start()
        trigger = when_sent(built, 100, lambda: os.kill(os.getpid(), signal.SIGINT))
        result = simulate(built)
        time.sleep(0.05)
        arm.stop()
        built.close()
        holds = arm.emulator.stats.hold_commands
    assert trigger.fired, "the loop never sent 100 commands"
    write_run(result, tmp_path, s, built.robot)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["failure_reason"] == "interrupted" and not summary["success"]
    assert 0.4 < summary["failure_time"] < 2.0
    assert summary["hold_commands"] == 1 and holds == 1  # the final hold reached the arm
    assert summary["loop_timing_ms"]["commands_sent"] >= 100
    trace = np.load(tmp_path / "trace.npz")
    assert len(trace["t"]) > 80 and (tmp_path / "tracking.png").exists()


def test_corrupted_serial_frames_are_rejected_and_counted():
    s = helix(1.5)
    s.hardware.emulator.corrupt_probability = 0.1
    s.hardware.emulator.seed = 7
    result, stats = run_with_emulator(s, via="serial")
    summary = result.summary
    assert summary["success"], summary["failure_reason"]
    assert summary["max_tracking_error"] < 0.05
    assert summary["frames_rejected"] >= 20
    assert summary["frames_rejected"] <= stats.statuses_corrupted + 3
    assert summary["frames_rejected_by_reason"]["crc"] >= 0.9 * summary["frames_rejected"]
    assert summary["statuses_rejected"] == 0
    assert summary["emulator"]["statuses_corrupted"] == stats.statuses_corrupted


def test_cli_run_emulate(tmp_path, capsys):
    from drake_cable.cli import main

    assert (
        main(["run", "bmarm_helix_hardware", "--emulate", "--duration", "0.5", "--out", str(tmp_path)]) == 0
    )
    out = capsys.readouterr().out
    assert "emulated arm in this process" in out and "loop [ms]: tick p50" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"] and summary["emulator"]["commands_applied"] > 0


def test_cli_emulate_lcm_refuses_memq(capsys):
    from drake_cable.cli import main

    assert main(["emulate", "bmarm_helix_hardware", "--transport", "lcm"]) == 2
    err = capsys.readouterr().err
    assert "hardware.lcm_url is 'memq://'" in err and "only works inside one process" in err


def test_cli_emulate_serial_then_run_serial_port(tmp_path):
    cli = [sys.executable, "-m", "drake_cable.cli"]
    env = dict(os.environ, LCM_DEFAULT_URL="memq://", PYTHONUNBUFFERED="1")
    emulator = subprocess.Popen(
        [*cli, "emulate", "bmarm_helix_hardware", "--transport", "serial"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        assert select.select([emulator.stdout], [], [], 60.0)[0], "emulate printed nothing"
        first = emulator.stdout.readline()
        assert first.startswith("serial: /dev/"), first
        device = first.split(": ", 1)[1].strip()
        assert os.path.exists(device)
        run = subprocess.run(
            [*cli, "run", "bmarm_helix_hardware", "--serial-port", device, "--duration", "1.0"]
            + ["--out", str(tmp_path), "--no-progress"],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
        )
        assert run.returncode == 0, run.stdout + run.stderr
        assert "success" in run.stdout and "loop [ms]" in run.stdout
        summary = json.loads((tmp_path / "summary.json").read_text())
        assert summary["success"] and summary["transport"] == "serial"
        assert summary["settings"]["hardware"]["serial_port"] == device
        assert all(summary["loop_timing_ms"][key] is not None for key in TIMING_KEYS)
    finally:
        emulator.send_signal(signal.SIGTERM)
        try:
            emulator.wait(timeout=20)
        except subprocess.TimeoutExpired:
            emulator.kill()
            raise
    assert emulator.returncode == 0
    assert "emulator stopped" in emulator.stderr.read()


def test_no_arm_fails_at_connect_with_a_hint():
    s = helix(1.0)
    s.hardware.connect_timeout = 0.3
    t0 = time.monotonic()
    result = run_scenario(s)  # memq:// with nobody on the other end
    summary = result.summary
    assert time.monotonic() - t0 < 10.0
    assert not summary["success"] and summary["failure_time"] == 0.0
    assert summary["failure_reason"].startswith(
        "watchdog: no status from the arm within connect_timeout 0.3 s"
    )
    assert "run --emulate" in summary["failure_reason"]  # memq only reaches an in-process arm
    assert summary["loop_timing_ms"]["commands_sent"] == 0 and summary["hold_commands"] == 1
