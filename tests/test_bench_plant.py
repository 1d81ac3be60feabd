"""The bare plant of ``bench controller``: the recorded generalized forces replayed from a C++
source reproduce the run's motion over each tick's period."""

import numpy as np

from drake_cable.bench.plant import recorded_generalized_forces, replay_bare_plant
from drake_cable.closed_loop import build_closed_loop
from drake_cable.run_loop import simulate
from drake_cable.scenario import load_scenario


def _run(name="bmarm_star", duration=0.3):
    scenario = load_scenario(name)
    scenario.duration = duration
    built = build_closed_loop(scenario)
    return built, simulate(built).trace


def test_replayed_forces_follow_the_run():
    built, trace = _run()
    robot = built.robot
    forces = recorded_generalized_forces(robot, trace)
    assert forces.shape == (len(trace["t"]), robot.plant.num_velocities())
    assert np.all(np.isfinite(forces)) and np.max(np.abs(forces)) > 0.0
    seconds, ends = replay_bare_plant(built, trace)
    assert seconds > 0.0
    # the state after each period against the run's next recorded state: the same motion up to
    # the force's change within the period (the run's cable forces −Lᵀf follow q within the
    # period, the replay holds the tick's value): at rest (the first tick) almost exactly, later
    # within a fraction of a tick's motion
    nq = robot.plant.num_positions()
    recorded_q = np.array([robot.info.to_drake_q(q) for q in trace["q"][1:]])
    step = np.max(np.abs(np.diff(np.asarray(trace["q"]), axis=0)))
    error = np.max(np.abs(ends[:-1, :nq] - recorded_q), axis=1)
    assert error[0] < 1e-3 * step, (error[0], step)
    assert np.max(error) < 0.2 * step, (np.max(error), step)


def test_zero_forces_let_the_arm_fall():
    built, trace = _run(duration=0.1)
    trace = dict(trace)
    trace["a"] = np.zeros_like(np.asarray(trace["a"]))
    _, ends = replay_bare_plant(built, trace)
    nq = built.robot.plant.num_positions()
    start = np.array([built.robot.info.to_drake_q(q) for q in trace["q"]])
    assert np.max(np.abs(ends[:, :nq] - start)) > 0.0


def test_the_plant_with_the_cable_system_replays_the_run_exactly():
    """Fed the recorded actuation, the plant with the run's cable force system does the run's
    arithmetic: each period ends at the run's next recorded state bit for bit (the bare plant,
    holding the tick's generalized force, only within a fraction of a tick's motion)."""
    from drake_cable.bench.plant import replay_plant_with_cables

    built, trace = _run()
    robot = built.robot
    seconds, ends = replay_plant_with_cables(built, trace)
    assert seconds > 0.0
    nq = robot.plant.num_positions()
    recorded_q = np.array([robot.info.to_drake_q(q) for q in trace["q"][1:]])
    recorded_v = np.array([robot.info.to_drake_v(v) for v in trace["v"][1:]])
    np.testing.assert_array_equal(ends[:-1, :nq], recorded_q)
    np.testing.assert_array_equal(ends[:-1, nq:], recorded_v)
