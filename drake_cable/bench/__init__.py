"""Benchmarks behind ``drake-cable bench ...``: medians and p99s of repeated timings, and the
ratios the performance goals are stated in, each measured within one run of one command.

* :mod:`~drake_cable.bench.model` — one tick's model terms, the cable force system, a plant step;
* :mod:`~drake_cable.bench.controller` — the tick against its floor (one daqp solve plus one
  Drake update of M, C, G) and a run against the bare plant (:mod:`~drake_cable.bench.plant`);
* :mod:`~drake_cable.bench.ilc` — ILC rollouts per second of the executors, and per worker against
  another version of the code side by side (``--baseline``);
* :mod:`~drake_cable.bench.executors` — rollouts/s against workers for the serial, process and Dask
  executors, with the per-rollout overhead of each;
* :mod:`~drake_cable.bench.growth` — the tick minus its QP solve against n and m on synthetic
  chains (:mod:`~drake_cable.bench.growth_robots`), with fits;
* :mod:`~drake_cable.bench.integration` — a run's integration error against RK3 at 0.25 ms, per
  scheme and step, with the wall time of each;
* :mod:`~drake_cable.bench.plant` — the bare plant, replaying a run's generalized forces;
* :mod:`~drake_cable.bench.hardware` — the real-time hardware loop against the emulated arm.

Timings are wall-clock on a possibly shared machine (:mod:`~drake_cable.bench.timing`).
"""

from drake_cable.bench.controller import CONTROLLER_SCENARIOS, bench_controller, summarize_controller
from drake_cable.bench.executors import bench_executors
from drake_cable.bench.growth import QUICK_SWEEPS, bench_growth, format_growth, summarize_growth
from drake_cable.bench.hardware import bench_hardware
from drake_cable.bench.ilc import bench_ilc, bench_ilc_against
from drake_cable.bench.integration import DEFAULT_SCHEMES, bench_integration
from drake_cable.bench.model import ROBOTS, bench_model
from drake_cable.bench.timing import format_table, loop_speed_figure, stats_us, time_calls

__all__ = [
    "CONTROLLER_SCENARIOS",
    "DEFAULT_SCHEMES",
    "QUICK_SWEEPS",
    "ROBOTS",
    "bench_controller",
    "bench_executors",
    "bench_growth",
    "bench_hardware",
    "bench_ilc",
    "bench_integration",
    "bench_ilc_against",
    "bench_model",
    "format_growth",
    "format_table",
    "loop_speed_figure",
    "stats_us",
    "summarize_controller",
    "summarize_growth",
    "time_calls",
]
