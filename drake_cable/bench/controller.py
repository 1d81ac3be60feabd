"""``bench controller``: the control tick against its floor, and a whole run against the bare
plant, per robot with every avoidance term on (Table III rows 3-5).

Per run of a scenario (``repeats`` runs):

* **in the run**: the tick and QP-solve times the controller records (p50 / p99);
* **replayed, one loop**: on the run's recorded states, references and θ, one full tick
  (``ReactiveLaw.step``) and its **floor**: one daqp solve of that tick's QP plus one Drake
  update of M, C, G (``SetPositionsAndVelocities``, ``CalcMassMatrix``, ``CalcBiasTerm``,
  ``CalcGravityGeneralizedForces`` on a plant context of its own). The loop visits every state
  twice, once tick-then-floor and once floor-then-tick, so that neither gets the other's warm
  caches; tick ÷ floor is the ratio of the two medians;
* **the bare plant** (:mod:`drake_cable.bench.plant`): rollout ÷ bare plant is the run's wall
  time (``simulate``: reset, ticks, plant, loggers, trace) over the bare plant's (each the
  median of ``passes`` turns, rollout, plant with cables and bare plant alternated);
* **where the rest goes**: the same replay with the run's cable force system in the loop (fed
  the recorded actuation): ``cables`` = that replay − the bare plant; ``ticks`` = the sum of
  the run's own tick times (``ReactiveLaw.step``, as the controller records them); ``rest`` =
  rollout − plant with cables − ticks: the controller system around its tick (port
  evaluations, the discrete update), the simulator's tick events and loggers, the run loop's
  checks and the trace.
"""

from __future__ import annotations

import time

import daqp
import numpy as np

from drake_cable.bench.plant import time_bare_plant, time_plant_with_cables
from drake_cable.bench.timing import percentiles, span
from drake_cable.closed_loop import build_closed_loop
from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.run_loop import simulate
from drake_cable.scenario import load_scenario

#: Scenarios with every avoidance term of each robot on (Table III rows 3-5).
CONTROLLER_SCENARIOS = {
    "bmarm": "bmarm_star_twisted_avoid",
    "spiderarm": "spiderarm_rose",
    "fastkit_planar": "fastkit_helix",
}


def replay_tick_and_floor(built, trace: dict) -> dict:
    """Per recorded tick of ``trace`` (a run of ``built``): tick, floor, and the floor's Drake and
    daqp parts [s], each an array over both passes (see the module docstring)."""
    law = built.controller.law
    robot = built.robot
    n = robot.n
    theta = built.controller.get_theta(built.controller.GetMyContextFromRoot(built.simulator.get_context()))
    states = np.asarray(trace["estimate"])
    refs = [np.concatenate(built.trajectory.evaluate(float(t))) for t in trace["t"]]
    qs = [np.array(s[:n]) for s in states]
    vs = [np.array(s[n:]) for s in states]
    x_drake = [np.concatenate([robot.info.to_drake_q(q), robot.info.to_drake_v(v)]) for q, v in zip(qs, vs)]
    plant = robot.plant
    context = plant.CreateDefaultContext()
    problems = [None] * len(qs)

    def tick(k):
        t0 = time.perf_counter()
        law.step(qs[k], vs[k], refs[k], theta)
        elapsed = time.perf_counter() - t0
        if problems[k] is None:
            problems[k] = tuple(np.array(a) for a in law.qp.daqp_arrays())
        return elapsed

    def floor(k):
        H, f, A, upper, lower, sense = problems[k]
        t0 = time.perf_counter()
        plant.SetPositionsAndVelocities(context, x_drake[k])
        plant.CalcMassMatrix(context)
        plant.CalcBiasTerm(context)
        plant.CalcGravityGeneralizedForces(context)
        t1 = time.perf_counter()
        daqp.solve(H, f, A, upper, lower, sense)
        t2 = time.perf_counter()
        return t2 - t0, t1 - t0, t2 - t1

    ticks, floors, drake, qp = [], [], [], []
    for k in range(len(qs)):  # tick first
        ticks.append(tick(k))
        f, d, s = floor(k)
        floors.append(f), drake.append(d), qp.append(s)
    for k in range(len(qs)):  # floor first
        f, d, s = floor(k)
        floors.append(f), drake.append(d), qp.append(s)
        ticks.append(tick(k))
    return {"tick": np.array(ticks), "floor": np.array(floors), "drake": np.array(drake), "qp": np.array(qp)}


def bench_controller(
    repeats: int = 1, duration: float | None = None, scenarios=None, passes: int = 3
) -> list[dict]:
    """Per robot and run: the run's tick and QP times, the replayed tick against its floor and
    the run against the bare plant (module docstring). ``scenarios``: robot → scenario name
    (default :data:`CONTROLLER_SCENARIOS`). Within a run the rollout, the plant with the cable
    system and the bare plant take turns ``passes`` times and each figure is the median over
    the passes, so that a change of the machine's load falls on all three alike."""
    rows = []
    for robot, name in (scenarios or CONTROLLER_SCENARIOS).items():
        scenario = load_scenario(name)
        if duration is not None:
            scenario.duration = duration
        built = build_closed_loop(scenario)
        for run in range(repeats):
            rollouts, bares, cabled, tick_sums = [], [], [], []
            for _ in range(max(passes, 1)):
                t0 = time.perf_counter()
                result = simulate(built)
                rollouts.append(time.perf_counter() - t0)
                tick_sums.append(
                    float(np.sum(ControllerDiagnostics(result.trace["diagnostics"].T).tick_time))
                )
                cabled.append(time_plant_with_cables(built, result.trace))
                bares.append(time_bare_plant(built, result.trace))
            rollout, bare = float(np.median(rollouts)), float(np.median(bares))
            with_cables, ticks = float(np.median(cabled)), float(np.median(tick_sums))
            diag = ControllerDiagnostics(result.trace["diagnostics"].T)
            replay = replay_tick_and_floor(built, result.trace)
            tick_p50 = float(np.median(replay["tick"]))
            floor_p50 = float(np.median(replay["floor"]))
            rows.append(
                {
                    "robot": robot,
                    "scenario": f"{name} ({scenario.run_duration():g} s, {scenario.controller.rate_hz:g} Hz), run {run + 1}",
                    "tick_in_run_ms": percentiles(diag.tick_time, 1e3),
                    "qp_in_run_ms": percentiles(diag.solve_time, 1e3),
                    "tick_ms": percentiles(replay["tick"], 1e3),
                    "floor_ms": percentiles(replay["floor"], 1e3),
                    "floor_drake_ms": percentiles(replay["drake"], 1e3),
                    "floor_daqp_ms": percentiles(replay["qp"], 1e3),
                    "tick_over_floor": f"{tick_p50 / floor_p50:.2f}",
                    "rollout_s": f"{rollout:.3f}",
                    "bare_plant_s": f"{bare:.3f}",
                    "rollout_over_bare": f"{rollout / bare:.2f}",
                    "cables_s": f"{with_cables - bare:.3f}",
                    "ticks_s": f"{ticks:.3f}",
                    "rest_s": f"{rollout - with_cables - ticks:.3f}",
                    "real_time_factor": f"{result.summary['real_time_factor']:.1f}x",
                }
            )
    return rows


def summarize_controller(rows: list[dict]) -> list[dict]:
    """Per robot, the ranges (lo-hi over the runs) of the replayed tick and floor p50s, tick ÷
    floor, and rollout ÷ bare plant (the figures the performance goals are stated in), and of
    the rollout's parts beyond the bare plant (cables, ticks, rest)."""
    out = []
    for robot in dict.fromkeys(r["robot"] for r in rows):
        mine = [r for r in rows if r["robot"] == robot]
        out.append(
            {
                "robot": robot,
                "runs": len(mine),
                "tick_p50_ms": span(r["tick_ms"][0] for r in mine),
                "floor_p50_ms": span(r["floor_ms"][0] for r in mine),
                "tick_over_floor": span(r["tick_over_floor"] for r in mine),
                "rollout_s": span(r["rollout_s"] for r in mine),
                "bare_plant_s": span(r["bare_plant_s"] for r in mine),
                "rollout_over_bare": span(r["rollout_over_bare"] for r in mine),
                "cables_s": span(r["cables_s"] for r in mine),
                "ticks_s": span(r["ticks_s"] for r in mine),
                "rest_s": span(r["rest_s"] for r in mine),
            }
        )
    return out
