"""The bare plant: the same robot's MultibodyPlant alone, with the same integrator, step and
duration as a closed-loop run, driven by the run's recorded generalized forces replayed from a
C++ source (a zero-order-hold ``TrajectorySource``), no Python system in the loop.

It is what a rollout would cost if the controller, the cable force system, the loggers and the
run loop were free: ``bench controller`` divides a whole run's wall time by it.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_cable.model.plant import build_plant


def recorded_generalized_forces(robot, trace: dict) -> np.ndarray:
    """(K, nv) the generalized force −Lᵀf + Aτ of each tick's actuation at that tick's state,
    Drake's velocity order (what the cable force system applied at the tick's first stage)."""
    out = np.zeros((len(trace["t"]), robot.plant.num_velocities()))
    A = robot.direct_actuation_matrix
    for k, (q, a) in enumerate(zip(trace["q"], trace["a"])):
        gen = robot.cable_generalized_force(q, a[: robot.m])
        if robot.p:
            tau = np.where(np.isfinite(a[robot.m :]), a[robot.m :], 0.0)
            gen = gen + A @ tau
        out[k] = robot.info.to_drake_v(gen)
    return out


def replay_bare_plant(built, trace: dict) -> tuple[float, np.ndarray]:
    """(seconds, ends): the bare plant integrated over the run of ``trace`` (a run of
    ``built``): at each tick the recorded state is set and the plant advanced to the next tick
    under that tick's recorded generalized force (so that it follows the run instead of
    drifting open loop), with ``built``'s integrator settings. ``ends`` (K, nq + nv): the
    state reached at the end of each tick's period, Drake's order. Only the advancing is
    timed."""
    robot = built.robot
    times = np.asarray(trace["t"])
    period = built.period
    forces = recorded_generalized_forces(robot, trace)
    builder = DiagramBuilder()
    plant = builder.AddSystem(build_plant(robot.spec, built.scenario.simulation.plant_time_step).plant)
    breaks = np.append(times, times[-1] + period)
    source = builder.AddSystem(
        TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, np.vstack([forces, forces[-1:]]).T))
    )
    builder.Connect(source.get_output_port(), plant.get_applied_generalized_force_input_port())
    simulator = Simulator(builder.Build())
    if built.scenario.simulation.plant_time_step == 0.0:
        ApplySimulatorConfig(built.scenario.simulation.simulator, simulator)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    states = np.hstack(
        [
            np.array([robot.info.to_drake_q(q) for q in trace["q"]]),
            np.array([robot.info.to_drake_v(v) for v in trace["v"]]),
        ]
    )
    ends = np.empty_like(states)
    simulator.Initialize()
    elapsed = 0.0
    for k in range(len(times)):
        plant.SetPositionsAndVelocities(plant_context, states[k])
        t0 = time.perf_counter()
        simulator.AdvanceTo(times[k] + period)
        elapsed += time.perf_counter() - t0
        ends[k] = plant.GetPositionsAndVelocities(plant_context)
    return elapsed, ends


def time_bare_plant(built, trace: dict) -> float:
    """Seconds of :func:`replay_bare_plant` (NaN for a run of fewer than two ticks)."""
    if len(trace["t"]) < 2:
        return float("nan")
    return replay_bare_plant(built, trace)[0]
