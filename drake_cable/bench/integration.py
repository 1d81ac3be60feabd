"""``bench integration``: a closed-loop run's integration error against a fine reference.

Per benchmark scenario (:data:`~drake_cable.bench.controller.CONTROLLER_SCENARIOS`), the run is
repeated with Drake's fixed-step RK3 at 0.25 ms (:data:`REFERENCE`, the reference the project's
determinism rules name) and with each candidate scheme; each candidate's trace is compared with
the reference's tick by tick:

* ``max|dx|`` [m]: the largest deviation of the operational point's position rows
  (``OperationalSpace.position_rows``, world frame), max over the ticks up to each horizon and
  over the rows;
* ``max|dq|`` [rad or m]: the same for the joint positions (model order);
* ``first |dx| > 1e-4 m`` [s]: the first tick where the runs part by more than 0.1 mm (the QP
  changing its active set at a slightly different time is what makes a closed loop's error
  jump; before that it grows smoothly);
* the candidate's wall time over the reference's, measured in the same command.

This is the table a change of integration scheme or step has to show (issue 14, goal 2). The
reference is a continuous plant; a candidate must be one too (``plant_time_step`` 0).
"""

from __future__ import annotations

import copy
import time

import numpy as np
from pydrake.systems.analysis import SimulatorConfig

from drake_cable.bench.controller import CONTROLLER_SCENARIOS
from drake_cable.closed_loop import build_closed_loop
from drake_cable.errors import DrakeCableError
from drake_cable.run_loop import simulate
from drake_cable.scenario import load_scenario

__all__ = ["DEFAULT_SCHEMES", "REFERENCE", "bench_integration", "integration_errors"]

#: The fine reference: RK3 with fixed 0.25 ms steps.
REFERENCE = ("runge_kutta3", 2.5e-4)
#: The scenarios' own scheme first, then two alternatives of about the same cost per step.
DEFAULT_SCHEMES = (("runge_kutta2", 1e-3), ("runge_kutta3", 1e-3), ("runge_kutta2", 5e-4))
#: A deviation this large [m] counts as the runs having parted.
PARTED = 1e-4


def _run(scenario, scheme: str, step: float):
    """(trace, wall time [s], failure reason or None, position rows of x) of one run."""
    s = copy.deepcopy(scenario)
    s.simulation.plant_time_step = 0.0
    s.simulation.simulator = SimulatorConfig(
        integration_scheme=scheme, max_step_size=step, use_error_control=False
    )
    built = build_closed_loop(s)
    start = time.perf_counter()
    result = simulate(built)
    wall = time.perf_counter() - start
    rows = built.robot.operational_space.position_rows
    return result.trace, wall, result.summary["failure_reason"], rows


def integration_errors(
    scenario_name: str,
    schemes=DEFAULT_SCHEMES,
    horizons: tuple[float, ...] = (5.0, 10.0),
    duration: float | None = None,
) -> list[dict]:
    """One row per (scheme, horizon) of ``scenario_name`` against :data:`REFERENCE` (see the
    module docstring). Horizons beyond the run are dropped and the run's own length is added.
    A candidate that fails (or whose reference fails) is compared up to its last tick, and the
    failure is in the row."""
    scenario = load_scenario(scenario_name)
    if duration is not None:
        scenario.duration = duration
    ref, ref_wall, ref_failure, space = _run(scenario, *REFERENCE)
    if ref_failure is not None:
        raise DrakeCableError(f"{scenario_name}: the reference run failed: {ref_failure}")
    length = float(ref["t"][-1]) if len(ref["t"]) else 0.0
    horizons = sorted({h for h in horizons if h < length} | {length})
    rows = []
    for scheme, step in schemes:
        trace, wall, failure, _ = _run(scenario, scheme, step)
        k = min(len(trace["t"]), len(ref["t"]))
        dx = np.abs(trace["x"][:k, space] - ref["x"][:k, space]).max(axis=1)
        dq = np.abs(trace["q"][:k] - ref["q"][:k]).max(axis=1)
        t = ref["t"][:k]
        parted = np.flatnonzero(dx > PARTED)
        for h in horizons:
            within = t <= h + 1e-9
            rows.append(
                {
                    "robot": scenario_name,
                    "scheme": f"{scheme} {step * 1e3:g} ms",
                    "horizon [s]": f"{h:g}",
                    "max|dx| [m]": f"{dx[within].max():.2e}" if within.any() else "-",
                    "max|dq|": f"{dq[within].max():.2e}" if within.any() else "-",
                    f"first |dx| > {PARTED:g} m [s]": f"{t[parted[0]]:.2f}" if len(parted) else "-",
                    "wall ÷ reference": f"{wall / ref_wall:.3g}",
                    "failure": failure or "-",
                }
            )
    return rows


def bench_integration(names=None, schemes=DEFAULT_SCHEMES, duration: float | None = None) -> list[dict]:
    """:func:`integration_errors` of every benchmark scenario (or of ``names``)."""
    rows = []
    for name in names or CONTROLLER_SCENARIOS.values():
        rows += integration_errors(name, schemes, duration=duration)
    return rows
