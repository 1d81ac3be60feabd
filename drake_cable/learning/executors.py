"""Executors run the rollouts of one ILC iteration: in-process (default), a local process
pool, or Dask distributed (optional, ``pip install drake-cable[dask]``), locally or on a cluster.
Workers get the scenario as YAML text and return :class:`~drake_cable.learning.records.RolloutRecord`
objects (plain data).

Every executor returns the records in the order of the θs it was given, and each rollout is a
deterministic function of θ (fresh reset, fixed seeds, deterministic QP solver), so the results
are identical bit for bit whichever executor runs them.

Each process-pool or Dask worker builds the scenario's diagram once when it starts; only θ
vectors and result dictionaries travel.
"""

from __future__ import annotations

import multiprocessing as mp
import os

from drake_cable.config.learning import EXECUTORS
from drake_cable.learning.records import RolloutRecord
from drake_cable.learning.rollout import RolloutWorker
from drake_cable.scenario import scenario_to_yaml

__all__ = ["EXECUTORS", "DaskExecutor", "ProcessExecutor", "SerialExecutor", "make_executor"]

_WORKER: RolloutWorker | None = None
_WORKER_ERROR: str | None = None


def _init_process_worker(scenario_yaml: str) -> None:
    # Never raise here: a pool whose initializer raises respawns workers forever. The error is
    # kept and every rollout of this worker then reports it as a failed rollout.
    global _WORKER, _WORKER_ERROR
    os.environ.setdefault("LCM_DEFAULT_URL", "memq://")
    try:
        _WORKER = RolloutWorker(scenario_yaml)
    except Exception as exc:  # noqa: BLE001
        _WORKER_ERROR = f"worker start-up failed: {type(exc).__name__}: {exc}"


def _run_in_process_worker(theta) -> RolloutRecord:
    if _WORKER is None:
        return RolloutRecord.failed(theta, _WORKER_ERROR or "worker start-up failed")
    return _WORKER.run(theta)


class SerialExecutor:
    """Rollouts one after the other in this process (one diagram, reset per rollout)."""

    name = "serial"

    def __init__(self, scenario):
        self.worker = RolloutWorker(scenario)
        self.workers = 1

    def map(self, thetas) -> list[RolloutRecord]:
        return [self.worker.run(t) for t in thetas]

    def close(self) -> None:
        pass


class ProcessExecutor:
    """A pool of ``workers`` local processes (``spawn`` start method: each worker imports
    pydrake afresh and builds its diagram once)."""

    name = "process"

    def __init__(self, scenario, workers: int):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        ctx = mp.get_context("spawn")
        self._pool = ctx.Pool(
            workers, initializer=_init_process_worker, initargs=(scenario_to_yaml(scenario),)
        )

    def map(self, thetas) -> list[RolloutRecord]:
        return self._pool.map(_run_in_process_worker, [list(map(float, t)) for t in thetas], chunksize=1)

    def close(self) -> None:
        self._pool.terminate()
        self._pool.join()


class DaskExecutor:
    """Dask distributed actors, each holding one diagram (``pip install 'drake-cable[dask]'``).

    ``address=None`` starts a private local cluster of ``workers`` processes bound to
    127.0.0.1 with no dashboard; otherwise it connects to an existing scheduler
    (``"tcp://host:8786"``) and uses up to ``workers`` of the Dask workers connected to it at
    start-up, one actor on each. (Ray was the first choice, but Ray 2.61's raylet, GCS and worker
    servers listen on all interfaces whatever ``node_ip_address`` says, so it cannot be
    confined to loopback on this machine.)
    """

    name = "dask"

    def __init__(self, scenario, workers: int, address: str | None = None):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:
            raise ValueError(
                "the dask executor needs dask distributed: pip install 'drake-cable[dask]'"
            ) from exc
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self._cluster = None
        if address is None:
            self._cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                scheduler_port=0,
                dashboard_address=None,
                worker_dashboard_address=None,
            )
            self._client = Client(self._cluster)
        else:
            self._client = Client(address)
        available = sorted(self._client.ncores())  # worker address: threads
        self.workers = max(1, min(workers, len(available)))
        text = scenario_to_yaml(scenario)
        # One actor per Dask worker while there are enough of them (actors placed freely could
        # share one worker and leave another idle); with none connected yet, wherever one comes.
        places = [[available[i]] if available else None for i in range(self.workers)]
        futures = [
            self._client.submit(
                RolloutWorker, text, actor=True, pure=False, workers=w, allow_other_workers=w is None
            )
            for w in places
        ]
        self._actors = [f.result() for f in futures]

    def map(self, thetas) -> list[RolloutRecord]:
        futures = [self._actors[i % self.workers].run(list(map(float, t))) for i, t in enumerate(thetas)]
        return [f.result() for f in futures]

    def close(self) -> None:
        self._actors = []
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str, scenario, workers: int = 1, address: str | None = None):
    """An executor by name: ``serial`` (default), ``process`` or ``dask``."""
    if kind == "serial":
        return SerialExecutor(scenario)
    if kind == "process":
        return ProcessExecutor(scenario, workers)
    if kind == "dask":
        return DaskExecutor(scenario, workers, address)
    raise ValueError(f"unknown executor {kind!r} (known: {', '.join(EXECUTORS)})")
