"""The ILC outer loop: learning with the expected rollout counts, identical results on every
executor, kill-and-resume, failed rollouts, and nothing recomputed."""

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drake_cable.learning.ilc import ILCError, run_ilc
from drake_cable.scenario import load_scenario


def bmarm_ps(iterations=2, duration=0.5):
    s = load_scenario("bmarm_star")
    s.name = "bmarm_star_ps"
    s.duration = duration
    s.theta.beta = 1e-2
    s.ilc.optimizer = "pattern_search"
    s.ilc.pattern_search.iterations = iterations
    return s


def history(out: Path) -> list[str]:
    return (out / "history.csv").read_text().splitlines()


def comparable_history(out: Path) -> list[list[str]]:
    rows = [line.split(",") for line in history(out)]
    wall = rows[0].index("wall_time_s")
    return [r[:wall] + r[wall + 1 :] for r in rows]


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ilc") / "serial"
    return run_ilc(bmarm_ps(), out), out


def test_short_ilc_improves_or_keeps_P_with_the_expected_rollouts(serial_run):
    result, out = serial_run
    r = result.report
    assert r["total_rollouts"] == 2 * 13  # 2(n + 2) + 1 = 13 for BMArm (n = 4), 2 iterations
    assert r["evaluations_per_iteration"] == [13, 13]
    assert r["P_theta0"] == pytest.approx(2.0)  # baseline normalisation: ρ_E + ρ_C
    assert r["best_P"] <= r["P_theta0"] + 1e-12
    assert all(b <= a + 1e-12 for a, b in zip(r["P_per_iteration"], r["P_per_iteration"][1:]))
    for key in (
        "settings",
        "theta0",
        "P_theta0",
        "best_theta",
        "best_P",
        "P_per_iteration",
        "evaluations_per_iteration",
        "total_rollouts",
        "wall_time_s",
    ):
        assert key in r
    assert len(history(out)) == 1 + 26
    for name in (
        "ilc.json",
        "P_over_iterations.png",
        "theta_over_iterations.png",
        "tracking_before_after.png",
        "cable_forces_before_after.png",
        "rollout_best/trace.npz",
        "rollout_theta0/summary.json",
    ):
        assert (out / name).exists(), name
    json.loads((out / "ilc.json").read_text())  # strict JSON


@pytest.mark.slow
def test_process_pool_gives_identical_history(serial_run, tmp_path):
    _, serial_out = serial_run
    out = tmp_path / "pool"
    result = run_ilc(bmarm_ps(), out, executor="process", workers=2)
    assert comparable_history(out) == comparable_history(serial_out)
    assert result.report["best_theta"] == json.loads((serial_out / "ilc.json").read_text())["best_theta"]


@pytest.mark.slow
def test_dask_local_cluster_gives_identical_history_on_loopback(serial_run, tmp_path):
    _, serial_out = serial_run
    out = tmp_path / "dask"
    run_ilc(bmarm_ps(), out, executor="dask", workers=2)
    assert comparable_history(out) == comparable_history(serial_out)


def test_existing_run_needs_resume_and_a_finished_run_is_not_recomputed(serial_run, monkeypatch):
    _, out = serial_run
    with pytest.raises(ILCError, match="--resume"):
        run_ilc(bmarm_ps(), out)
    before = (out / "history.csv").stat().st_mtime_ns

    def no_rollouts(*args, **kwargs):
        raise AssertionError("a finished run must not run rollouts again")

    monkeypatch.setattr("drake_cable.learning.executors.RolloutWorker", no_rollouts)
    monkeypatch.setattr("drake_cable.learning.rollout.RolloutWorker", no_rollouts)
    again = run_ilc(bmarm_ps(), out, resume=True)
    assert again.resumed and (out / "history.csv").stat().st_mtime_ns == before
    assert again.report["best_P"] == json.loads((out / "ilc.json").read_text())["best_P"]
    with pytest.raises(ILCError, match="different settings"):
        run_ilc(bmarm_ps(iterations=3), out, resume=True)


def test_failed_rollouts_score_infinity_and_the_learning_goes_on(tmp_path):
    s = bmarm_ps(iterations=1, duration=1.0)
    s.simulation.max_tracking_error = 0.0025  # θ₀ stays below; the largest-β poll point does not
    result = run_ilc(s, tmp_path / "fail")
    records = json.loads((tmp_path / "fail" / "checkpoint.json").read_text())["records"]
    failed = [r for r in records if not r["success"]]
    assert failed and all(r["P"] == math.inf for r in failed)
    assert "tracking error" in failed[0]["failure_reason"]
    assert result.report["total_rollouts"] == 13 and result.report["failed_rollouts"] == len(failed)
    assert math.isfinite(result.report["best_P"])


def test_particle_swarm_rollout_count_includes_the_theta0_baseline(tmp_path):
    s = load_scenario("bmarm_helix_ilc")
    s.duration = 0.3
    s.ilc.particle_swarm.particles = 3
    s.ilc.particle_swarm.iterations = 2
    r = run_ilc(s, tmp_path / "pso").report
    assert r["total_rollouts"] == 3 * 2 + 1
    assert r["evaluations_per_iteration"] == [3, 3]
    lower, upper = np.array(s.ilc.lower), np.array(s.ilc.upper)
    for line in history(tmp_path / "pso")[1:]:
        theta = np.array([float(x) for x in line.split(",")[-6:]])
        assert np.all(theta >= lower - 1e-12) and np.all(theta <= upper + 1e-12)


# The killed run: the CLI in a subprocess whose checkpoint writer SIGKILLs the process right after
# the first checkpoint (the end of iteration 1), so the kill lands at the same point on any machine.
_KILL_AFTER_FIRST_CHECKPOINT = """
import os, signal, sys
from drake_cable.cli import main
from drake_cable.learning import ilc
save = ilc._save
def save_then_die(*args, **kwargs):
    save(*args, **kwargs)
    os.kill(os.getpid(), signal.SIGKILL)
ilc._save = save_then_die
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.slow
def test_kill_and_resume_gives_the_uninterrupted_result(serial_run, tmp_path):
    _, serial_out = serial_run
    scenario_file = tmp_path / "bmarm_star_ps.yaml"
    scenario_file.write_text(_scenario_yaml())
    out = tmp_path / "killed"
    args = ["ilc", str(scenario_file), "--out", str(out), "--no-progress"]
    env = dict(os.environ, LCM_DEFAULT_URL="memq://")
    killed = subprocess.run(
        [sys.executable, "-c", _KILL_AFTER_FIRST_CHECKPOINT, *args], env=env, capture_output=True, timeout=600
    )
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    state = json.loads((out / "checkpoint.json").read_text())
    assert not state["finished"] and len(state["iterations"]) == 1
    assert len(history(out)) == 1 + 13  # the history agrees with the checkpoint: iteration 1 only
    cmd = [sys.executable, "-m", "drake_cable.cli", *args]
    resumed = subprocess.run(cmd + ["--resume"], env=env, capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed" in resumed.stdout
    assert comparable_history(out) == comparable_history(serial_out)
    a = json.loads((out / "ilc.json").read_text())
    b = json.loads((serial_out / "ilc.json").read_text())
    assert a["best_theta"] == b["best_theta"] and a["best_P"] == b["best_P"] and a["total_rollouts"] == 26


def _scenario_yaml() -> str:
    """bmarm_ps() as a file (the killed run runs in a subprocess)."""
    text = (Path(__file__).resolve().parents[1] / "diagrams" / "bmarm_star.yaml").read_text()
    text = text.replace("name: bmarm_star", "name: bmarm_star_ps").replace("beta: 0.0", "beta: 1.0e-2")
    return text + "duration: 0.5\nilc:\n  optimizer: pattern_search\n  pattern_search: {iterations: 2}\n"
