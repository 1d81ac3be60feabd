"""The whole hardware loop against the emulated arm.

The functional tests run the arm on the lock-step clock (:mod:`drake_cable.emulator.lockstep`):
its time moves only when the loop asks, so they give the same result on any machine, loaded or
not — tracking over in-process LCM (memq://) and over a serial pseudo-terminal, the watchdog on a
lost arm, corrupted frames, Ctrl-C, and the CLI pairs (``run --emulate --lockstep``; ``emulate
--lockstep`` with ``run --serial-port --lockstep-clock``). The real-time tests that remain assert
only what holds on every machine: the run ends (no hang) with success or a named watchdog
failure, a hold command was sent, the outputs are complete, and the emulator's child process never
outlives its parent on any exit path.

No network: LCM only through one shared memq:// DrakeLcm, serial only through ptys.
"""

import json
import os
import select
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from drake_cable.closed_loop import build_closed_loop
from drake_cable.emulator.in_process import emulated_arm
from drake_cable.outputs import write_run
from drake_cable.run_loop import simulate
from drake_cable.runner import run_scenario, run_with_emulator
from drake_cable.scenario import load_scenario

PERIOD = 0.005
CLI = [sys.executable, "-m", "drake_cable.cli"]
ENV = dict(os.environ, LCM_DEFAULT_URL="memq://", PYTHONUNBUFFERED="1", MPLBACKEND="Agg")
TIMEOUT = 300  # [s] one generous bound per subprocess: it only catches a hang


@pytest.fixture(autouse=True)
def _no_network_lcm(monkeypatch):
    monkeypatch.setenv("DRAKE_ALLOW_NETWORK", "0")


def helix(duration: float):
    """The shipped BMArm hardware helix at the 10 s pace of bmarm_helix_ilc, with the shipped
    watchdog (10 periods)."""
    s = load_scenario("bmarm_helix_hardware")
    s.trajectory.duration = 10.0  # the ILC scenario's helix: more motion in the first seconds
    s.duration = duration
    return s


class HookedClock:
    """A lock-step clock that calls ``hook(t)`` before each advance of the arm to t."""

    def __init__(self, clock, hook):
        self.clock = clock
        self.hook = hook
        self.error = None

    def advance(self, t, command_seq):
        self.hook(t)
        seq = self.clock.advance(t, command_seq)
        self.error = getattr(self.clock, "error", None)
        return seq

    def close(self):
        self.clock.close()


def lockstep_run(s, via, hook=None, tmp_path=None):
    """One lock-step run against an in-process arm; returns (result, arm, built)."""
    with emulated_arm(s, via, lockstep=True) as arm:
        clock = arm.clock if hook is None else HookedClock(arm.clock, hook)
        built = build_closed_loop(s, transport=arm.transport, clock=clock)
        try:
            result = simulate(built)
        finally:
            built.close()
        if tmp_path is not None:
            write_run(result, tmp_path, s, built.robot)
        return result, arm, built


@pytest.mark.parametrize("via", ["lcm", "serial"])
def test_helix_tracks_against_the_emulated_arm(via, tmp_path):
    duration = 2.5
    s = helix(duration)
    result, arm, built = lockstep_run(s, via, tmp_path=tmp_path)
    stats = arm.emulator.stats
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"], summary["failure_reason"]
    assert summary["max_tracking_error"] < 0.02
    timing = summary["loop_timing_ms"]
    assert timing["clock"] == "lock-step" and summary["loop_priority"] == "lock-step"
    n = round(duration / PERIOD)
    assert timing["commands_sent"] == timing["commands_acknowledged"] == n
    # in lock-step the arm answers at the next status (1 ms grid) after the command (0.5 ms)
    assert timing["latency_p50"] == pytest.approx(0.5, abs=1e-6)
    assert timing["period_jitter_max"] < 1e-6 and timing["deadline_misses"] == 0
    assert summary["frames_rejected"] == 0 and summary["statuses_rejected"] == 0
    assert summary["hold_commands"] == 1 and not summary["watchdog_tripped"]
    assert stats.commands_applied == n + 1 and stats.hold_commands == 1  # the final hold applied
    assert stats.max_stretch < 1e-2  # the cables stretch a few mm at most
    # The emulated arm really moved along the helix (not only the estimate).
    trace = np.load(tmp_path / "trace.npz")
    x_true = built.robot.operational_point(arm.emulator.q)
    assert np.linalg.norm(trace["x_d"][-1] - trace["x_d"][0]) > 0.01
    assert np.linalg.norm(x_true - trace["x_d"][-1]) < 0.01
    assert trace["commanded_lengths"].shape == trace["measured_lengths"].shape == (n, 6)
    assert np.abs(trace["commanded_lengths"] - trace["measured_lengths"]).max() < 0.01
    assert (tmp_path / "tracking.png").stat().st_size > 1000


def test_lockstep_runs_are_deterministic():
    """The same lock-step run twice gives the same trace, bit for bit."""
    s = helix(0.5)
    a, _, _ = lockstep_run(s, "serial")
    b, _, _ = lockstep_run(s, "serial")
    np.testing.assert_array_equal(a.trace["q"], b.trace["q"])  # deterministic
    np.testing.assert_array_equal(a.trace["a"], b.trace["a"])


@pytest.mark.parametrize("how", ["stop", "close_serial"])
def test_losing_the_arm_trips_the_watchdog(how):
    s = helix(4.0)
    lost_at = 1.0  # loop time [s]
    arms = {}

    def lose(t):
        if t >= lost_at and "lost" not in arms:
            arms["lost"] = t
            arm = arms["arm"]
            arm.emulator.stop()
            if how == "close_serial":  # as if the arm's computer died: its end of the pty closes
                arm.emulator.transport.close()

    with emulated_arm(s, "lcm" if how == "stop" else "serial", lockstep=True) as arm:
        arms["arm"] = arm
        built = build_closed_loop(s, transport=arm.transport, clock=HookedClock(arm.clock, lose))
        result = simulate(built)
        built.close()
    summary = result.summary
    assert "lost" in arms
    assert not summary["success"]
    assert summary["failure_reason"].startswith("watchdog: no valid arm status for 10 control periods")
    assert summary["watchdog_tripped"] and summary["hold_commands"] >= 1
    # the 10th receive event without a status after the loss, then the tick that sees it
    assert lost_at < summary["failure_time"] < lost_at + 12 * PERIOD
    if how == "close_serial":
        assert "(receive: " in summary["failure_reason"]  # the link error is named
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
    sent = {}

    def interrupt(t):
        if t >= 0.5 and not sent:
            sent["at"] = t
            os.kill(os.getpid(), signal.SIGINT)

    result, arm, built = lockstep_run(s, "lcm", hook=interrupt, tmp_path=tmp_path)
    assert sent
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["failure_reason"] == "interrupted" and not summary["success"]
    assert 0.45 < summary["failure_time"] < 0.6
    assert summary["hold_commands"] == 1 and arm.emulator.stats.hold_commands == 1  # it reached the arm
    assert summary["loop_timing_ms"]["commands_sent"] >= 90
    trace = np.load(tmp_path / "trace.npz")
    assert len(trace["t"]) >= 90 and (tmp_path / "tracking.png").exists()


def test_corrupted_serial_frames_are_rejected_and_counted():
    s = helix(1.5)
    s.hardware.emulator.corrupt_probability = 0.1
    s.hardware.emulator.seed = 7
    result, arm, _ = lockstep_run(s, "serial")
    summary, stats = result.summary, arm.emulator.stats
    assert summary["success"], summary["failure_reason"]
    assert summary["max_tracking_error"] < 0.02
    assert stats.statuses_corrupted >= 100  # ~10 % of 1.5 s × 1000 Hz
    assert summary["frames_rejected"] == stats.statuses_corrupted  # every damaged frame, no other
    assert summary["frames_rejected_by_reason"]["crc"] >= 0.9 * summary["frames_rejected"]
    assert summary["statuses_rejected"] == 0


def test_the_same_corruption_gives_the_same_run():
    s = helix(0.5)
    s.hardware.emulator.corrupt_probability = 0.2
    s.hardware.emulator.drop_probability = 0.1
    a, arm_a, _ = lockstep_run(s, "serial")
    b, arm_b, _ = lockstep_run(s, "serial")
    assert a.summary["frames_rejected"] == b.summary["frames_rejected"] > 0
    np.testing.assert_array_equal(a.trace["q"], b.trace["q"])


def test_run_with_emulator_in_a_child_process_in_lockstep(tmp_path):
    s = helix(1.0)
    result, stats = run_with_emulator(s, tmp_path, lockstep=True)
    summary = result.summary
    assert summary["success"], summary["failure_reason"]
    assert summary["emulator"]["where"].startswith("child process")
    assert summary["emulator"]["clock"] == "lock-step"
    assert stats.commands_applied == round(1.0 / PERIOD) + 1
    assert (tmp_path / "summary.json").is_file() and (tmp_path / "trace.npz").is_file()
    # the same numbers as the in-process lock-step run over the same serial link
    same, _, _ = lockstep_run(s, "serial")
    np.testing.assert_array_equal(result.trace["q"], same.trace["q"])


def check_complete_outputs(out, summary):
    """A run's outputs are complete and agree: the trace has a row per tick up to the end."""
    trace = np.load(out / "trace.npz")
    end = summary["failure_time"] if summary["failure_time"] is not None else None
    n = len(trace["t"])
    assert n == summary["ticks"]
    if end is not None:
        assert n == round(end / PERIOD) + 1 or n == round(end / PERIOD)
    assert summary["hold_commands"] >= 1  # whatever ended the run, it held the arm


def test_cli_run_emulate_real_time(tmp_path):
    """Real time on whatever machine runs this: the run ends, with success or a named watchdog
    failure, with complete outputs and the hold sent; the emulator's child is gone after."""
    run = subprocess.run(
        [*CLI, "run", "bmarm_helix_hardware", "--emulate", "--duration", "0.5", "--out", str(tmp_path)]
        + ["--no-progress"],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=ENV,
    )
    assert run.returncode in (0, 1), run.stdout + run.stderr
    assert "emulated arm in a child process" in run.stdout and "loop [ms]: tick p50" in run.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"] or summary["failure_reason"].startswith(("watchdog", "deadline"))
    assert summary["emulator"]["where"].startswith("child process")
    assert summary["loop_timing_ms"]["clock"] == "real time"
    assert "deadline_misses" in summary["loop_timing_ms"] and summary["emulator"]["statuses_sent"] > 0
    check_complete_outputs(tmp_path, summary)
    pid = int(summary["emulator"]["where"].split()[2])
    assert not _alive(pid)


@pytest.mark.slow
def test_cli_run_emulate_lockstep(tmp_path):
    run = subprocess.run(
        [*CLI, "run", "bmarm_helix_hardware", "--emulate", "--lockstep", "--duration", "1.0"]
        + ["--out", str(tmp_path), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=ENV,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"] and summary["loop_timing_ms"]["clock"] == "lock-step"
    assert summary["max_tracking_error"] < 0.02


def test_cli_emulate_lcm_refuses_memq(capsys):
    from drake_cable.cli import main

    assert main(["emulate", "bmarm_helix_hardware", "--transport", "lcm"]) == 2
    err = capsys.readouterr().err
    assert "hardware.lcm.lcm_url is 'memq://'" in err and "only works inside one process" in err


@pytest.mark.slow
def test_cli_emulate_serial_lockstep_then_run_serial_port(tmp_path):
    emulator = subprocess.Popen(
        [*CLI, "emulate", "bmarm_helix_hardware", "--transport", "serial", "--lockstep"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    try:
        assert select.select([emulator.stdout], [], [], TIMEOUT)[0], "emulate printed nothing"
        first = emulator.stdout.readline()
        assert first.startswith("serial: /dev/"), first
        device = first.split(": ", 1)[1].strip()
        second = emulator.stdout.readline()
        assert second.startswith("lockstep: "), second
        clock = second.split(": ", 1)[1].strip()
        run = subprocess.run(
            [*CLI, "run", "bmarm_helix_hardware", "--serial-port", device, "--lockstep-clock", clock]
            + ["--duration", "1.0", "--out", str(tmp_path), "--no-progress"],
            capture_output=True,
            text=True,
            timeout=TIMEOUT,
            env=ENV,
        )
        assert run.returncode == 0, run.stdout + run.stderr
        assert "success" in run.stdout and "loop [ms]" in run.stdout
        summary = json.loads((tmp_path / "summary.json").read_text())
        assert summary["success"] and summary["transport"] == "serial"
        assert summary["loop_timing_ms"]["clock"] == "lock-step"
        assert summary["settings"]["hardware"]["serial_port"] == device
        assert summary["max_tracking_error"] < 0.02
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
    result = run_scenario(s)  # memq:// with nobody on the other end
    summary = result.summary
    assert not summary["success"] and summary["failure_time"] == 0.0
    assert summary["failure_reason"].startswith(
        "watchdog: no status from the arm within connect_timeout 0.3 s"
    )
    assert "run --emulate" in summary["failure_reason"]  # memq only reaches an in-process arm
    assert summary["loop_timing_ms"]["commands_sent"] == 0 and summary["hold_commands"] == 1


# ------------------------------------------------------------------ the child never outlives its parent


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # Linux: a zombie (ended, not yet reaped) is not alive
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return True


def _wait_gone(pid: int, timeout: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not _alive(pid):
            return True
        time.sleep(0.05)
    return False


def _start_run(tmp_path, *extra):
    """``drake-cable run --emulate`` in its own process group (as a terminal starts it), SIGINT
    at its default so that Python turns it into KeyboardInterrupt; returns (process, child pid)."""
    proc = subprocess.Popen(
        [*CLI, "run", "bmarm_helix_hardware", "--emulate", "--out", str(tmp_path), "--no-progress", *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + TIMEOUT
    line = ""
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if line.startswith("emulated arm: child process") or not line:
            break
    assert line.startswith("emulated arm: child process"), line + proc.stderr.read()
    pid = int(line.split()[4])
    started = proc.stdout.readline()  # the loop runs: Ctrl-C now interrupts a run, not a start-up
    assert started.startswith("connected: the loop runs") or "FAILED" in started, started
    return proc, pid


@pytest.mark.slow
@pytest.mark.parametrize("how", ["ctrl_c", "sigterm", "sigkill", "failure"])
def test_the_emulator_process_never_outlives_the_run(how, tmp_path):
    extra = ["--set", "hardware.emulator.stop_after=0.3"] if how == "failure" else ["--duration", "60"]
    proc, pid = _start_run(tmp_path, *extra)
    assert _alive(pid)
    if how == "ctrl_c":
        os.killpg(proc.pid, signal.SIGINT)  # the whole foreground group, as a terminal does
    elif how == "sigterm":
        proc.send_signal(signal.SIGTERM)
    elif how == "sigkill":
        proc.kill()
    try:
        code = proc.wait(timeout=TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _wait_gone(pid), f"the emulator process {pid} outlived its parent ({how})"
    if how == "sigkill":
        return
    out = proc.stdout.read()
    summary = json.loads((tmp_path / "summary.json").read_text())
    if how == "failure":  # the lost arm, or a machine so busy that the loop fell behind first
        assert code == 1 and summary["failure_reason"].startswith(("watchdog", "deadline")), out
    else:
        assert code == 130, out
        assert summary["failure_reason"].startswith("interrupted")
    check_complete_outputs(tmp_path, summary)
