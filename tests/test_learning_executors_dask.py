"""The Dask executor against a cluster started the way a lab starts one: a ``dask scheduler`` and
two ``dask worker`` processes (subprocesses here, bound to 127.0.0.1 only). ``drake-cable ilc
--executor dask --scheduler tcp://…`` learns exactly what the serial executor learns, the
rollouts spread over both workers, a rollout's whole trace comes back bit for bit, and nothing
of the cluster listens beyond loopback."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import psutil
import pytest
from dask.distributed import Client

from drake_cable.cli import main
from drake_cable.control.diagnostics import DIAGNOSTIC_FIELDS, TIMING_FIELDS
from drake_cable.learning.executors import DaskExecutor, SerialExecutor
from drake_cable.scenario import apply_overrides, load_scenario

#: The short ILC of tests/test_learning_ilc.py (bmarm_star, pattern search, β = 0.01, 2
#: iterations of 0.5 s rollouts: 26 rollouts) as command-line overrides.
ILC_ARGS = [
    "ilc",
    "bmarm_star",
    "--set",
    "name=bmarm_star_ps",
    "--set",
    "theta.beta=0.01",
    "--set",
    "ilc.optimizer=pattern_search",
    "--iterations",
    "2",
    "--duration",
    "0.5",
    "--no-progress",
    "--no-animation",
]
START_TIMEOUT_S = 120  # generous: catches a cluster that never comes up, not a slow one


def dask_command() -> str:
    """The ``dask`` command of this environment (next to the interpreter, as pip installs it)."""
    here = Path(sys.executable).parent / "dask"
    found = str(here) if here.exists() else shutil.which("dask")
    assert found, "the dask command is missing: pip install -e '.[dev]' (or '.[dask]')"
    return found


@dataclass
class LabCluster:
    address: str
    processes: list[subprocess.Popen]
    logs: list[Path]


def _start(cmd: list[str], log: Path, env: dict) -> subprocess.Popen:
    # Its own session: the process group holds the nanny's worker process too, so teardown
    # reaches every process of it.
    with open(log, "wb") as f:
        return subprocess.Popen(
            cmd, stdout=f, stderr=subprocess.STDOUT, env=env, start_new_session=True, cwd=log.parent
        )


def _stop(processes: list[subprocess.Popen]) -> None:
    """SIGTERM to every process group (workers first), then SIGKILL what is left."""
    for p in reversed(processes):
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + 20
    for p in reversed(processes):
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(p.pid, signal.SIGKILL)  # stragglers of the group, or the leader itself
        except ProcessLookupError:
            pass
        p.wait()


def _scheduler_address(file: Path, scheduler: subprocess.Popen, log: Path) -> str:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        assert scheduler.poll() is None, f"dask scheduler ended:\n{log.read_text()}"
        try:
            return json.loads(file.read_text())["address"]
        except (FileNotFoundError, json.JSONDecodeError, KeyError):
            time.sleep(0.1)
    raise AssertionError(f"no scheduler address in {file} after {START_TIMEOUT_S} s:\n{log.read_text()}")


@pytest.fixture(scope="module")
def lab_cluster(tmp_path_factory):
    root = tmp_path_factory.mktemp("dask_lab")
    env = dict(os.environ, LCM_DEFAULT_URL="memq://")
    dask = dask_command()
    loopback = ["--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0"]
    processes, logs = [], [root / "scheduler.log"]
    try:
        file = root / "scheduler.json"
        scheduler = [dask, "scheduler", *loopback, "--port", "0", "--scheduler-file", str(file)]
        scheduler += ["--idle-timeout", "900"]  # should this test process be killed outright
        processes.append(_start(scheduler, logs[0], env))
        address = _scheduler_address(file, processes[0], logs[0])
        for i in (1, 2):
            logs.append(root / f"worker{i}.log")
            (root / f"worker{i}").mkdir()
            worker = [dask, "worker", address, *loopback, "--nworkers", "1", "--nthreads", "1"]
            worker += ["--name", f"lab-{i}", "--local-directory", str(root / f"worker{i}")]
            worker += ["--death-timeout", "60"]  # a worker whose scheduler went away ends itself
            processes.append(_start(worker, logs[-1], env))
        with Client(address, timeout=START_TIMEOUT_S) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT_S)
        yield LabCluster(address, processes, logs)
    finally:
        _stop(processes)


def comparable(out: Path) -> tuple[list[list[str]], list[dict]]:
    """history.csv and the checkpoint's records (θ, outcome, parts of P, summary numbers),
    without the wall times."""
    rows = [line.split(",") for line in (out / "history.csv").read_text().splitlines()]
    wall = rows[0].index("wall_time_s")
    records = json.loads((out / "checkpoint.json").read_text())["records"]
    for r in records:
        r.pop("wall_time_s")
    return [r[:wall] + r[wall + 1 :] for r in rows], records


@pytest.mark.slow
def test_ilc_on_a_lab_cluster_learns_what_the_serial_executor_learns(lab_cluster, tmp_path):
    assert main(ILC_ARGS + ["--out", str(tmp_path / "serial")]) == 0
    dask_args = ["--executor", "dask", "--scheduler", lab_cluster.address, "--workers", "2"]
    assert main(ILC_ARGS + ["--out", str(tmp_path / "dask"), *dask_args]) == 0
    history, records = comparable(tmp_path / "dask")
    assert len(history) == 1 + 26 and len(records) == 26
    assert (history, records) == comparable(tmp_path / "serial")
    a = json.loads((tmp_path / "dask" / "ilc.json").read_text())
    b = json.loads((tmp_path / "serial" / "ilc.json").read_text())
    assert (a["best_theta"], a["best_P"], a["P_per_iteration"]) == (
        b["best_theta"],
        b["best_P"],
        b["P_per_iteration"],
    )
    assert a["best_P"] < a["P_theta0"]  # it learnt something, so the comparison is not vacuous


@pytest.mark.slow
def test_one_actor_per_worker_and_a_rollout_trace_comes_back_bit_for_bit(lab_cluster):
    scenario = apply_overrides(load_scenario("bmarm_star"), ["name=bmarm_star_ps", "theta.beta=0.01"])
    scenario.duration = 0.5
    theta = scenario.theta0(4) + np.array([0.5, 0.0, -0.5, 0.0, 0.0, 0.5])
    ex = DaskExecutor(scenario, workers=3, address=lab_cluster.address)  # asks for more than there are
    try:
        assert ex.workers == 2
        with Client(lab_cluster.address) as client:
            per_worker = client.run(lambda dask_worker: len(dask_worker.state.actors))
        assert sorted(per_worker.values()) == [1, 1], per_worker
        remote = [actor.run(list(theta), keep_trace=True).result() for actor in ex._actors]
    finally:
        ex.close()
    local = SerialExecutor(scenario).worker.run(theta, keep_trace=True)
    assert local.success and local.trace
    for rec in remote:  # exact equality (NaN equal to NaN: P_D is NaN for a cable-only robot)
        np.testing.assert_equal(
            (rec.success, rec.parts, rec.summary), (local.success, local.parts, local.summary)
        )
        assert rec.trace.keys() == local.trace.keys()
        for key, value in local.trace.items():
            np.testing.assert_array_equal(untimed(key, rec.trace[key]), untimed(key, value), err_msg=key)


def untimed(key: str, value) -> np.ndarray:
    """A trace entry without its wall-clock columns (the QP's and the tick's run times)."""
    value = np.asarray(value)
    if key != "diagnostics":
        return value
    assert value.shape[1] == len(DIAGNOSTIC_FIELDS)
    return np.delete(value, [DIAGNOSTIC_FIELDS.index(name) for name in TIMING_FIELDS], axis=1)


@pytest.mark.slow
def test_nothing_of_the_cluster_listens_beyond_loopback(lab_cluster):
    listening = []
    for p in lab_cluster.processes:
        leader = psutil.Process(p.pid)
        for proc in [leader, *leader.children(recursive=True)]:
            connections = (getattr(proc, "net_connections", None) or proc.connections)(kind="inet")
            listening += [c.laddr for c in connections if c.status == psutil.CONN_LISTEN]
    # scheduler + its HTTP server, and per worker: nanny, worker, the worker's HTTP server
    assert len(listening) >= 2 + 2 * 3, listening
    assert {addr.ip for addr in listening} == {"127.0.0.1"}, listening
