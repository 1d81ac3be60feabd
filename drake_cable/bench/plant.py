"""The bare plant: the same robot's MultibodyPlant alone, with the same integrator, step and
duration as a closed-loop run, driven by the run's recorded generalized forces replayed from a
C++ source (a zero-order-hold ``TrajectorySource``), no Python system in the loop.

It is what a rollout would cost if the controller, the cable force system, the loggers and the
run loop were free: ``bench controller`` divides a whole run's wall time by it. The same replay
with the run's cable force system in the loop (fed the recorded actuation) tells the cable
system's share apart from the controller's and the run loop's.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_cable.model.plant import build_plant
from drake_cable.systems.robot_plant import add_cable_robot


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


def _replay(built, trace: dict, with_cables: bool) -> tuple[float, np.ndarray]:
    """(seconds, ends) of the plant replaying ``trace`` tick by tick (see
    :func:`replay_bare_plant`); ``with_cables``: the cable force system in the loop, fed the
    recorded actuation (else the recorded generalized forces)."""
    robot = built.robot
    times = np.asarray(trace["t"])
    period = built.period
    sim = built.scenario.simulation
    builder = DiagramBuilder()
    breaks = np.append(times, times[-1] + period)
    if with_cables:
        systems = add_cable_robot(builder, robot, time_step=sim.plant_time_step, force_mode=sim.force_mode)
        plant, values, port = (
            systems.plant,
            np.asarray(trace["a"]),
            systems.actuation.GetInputPort("actuation"),
        )
    else:
        plant = builder.AddSystem(build_plant(robot.spec, sim.plant_time_step).plant)
        values = recorded_generalized_forces(robot, trace)
        port = plant.get_applied_generalized_force_input_port()
    if with_cables:  # a_k held over the whole period, its end included (the run's last stage)
        source = builder.AddSystem(ConstantVectorSource(values[0]))
    else:
        source = builder.AddSystem(
            TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, np.vstack([values, values[-1:]]).T))
        )
    builder.Connect(source.get_output_port(), port)
    simulator = Simulator(builder.Build())
    if sim.plant_time_step == 0.0:
        ApplySimulatorConfig(sim.simulator, simulator)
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
    held = (
        source.get_mutable_source_value(source.GetMyMutableContextFromRoot(context)) if with_cables else None
    )
    for k in range(len(times)):
        plant.SetPositionsAndVelocities(plant_context, states[k])
        if held is not None:
            held.SetFromVector(values[k])
        t0 = time.perf_counter()
        simulator.AdvanceTo((k + 1) * period)  # the run's tick times, k·T_s, to the last bit
        elapsed += time.perf_counter() - t0
        ends[k] = plant.GetPositionsAndVelocities(plant_context)
    return elapsed, ends


def replay_bare_plant(built, trace: dict) -> tuple[float, np.ndarray]:
    """(seconds, ends): the bare plant integrated over the run of ``trace`` (a run of
    ``built``): at each tick the recorded state is set and the plant advanced to the next tick
    under that tick's recorded generalized force (so that it follows the run instead of
    drifting open loop), with ``built``'s integrator settings. ``ends`` (K, nq + nv): the
    state reached at the end of each tick's period, Drake's order. Only the advancing is
    timed."""
    return _replay(built, trace, with_cables=False)


def replay_plant_with_cables(built, trace: dict) -> tuple[float, np.ndarray]:
    """(seconds, ends) as :func:`replay_bare_plant`, but with the run's cable force system
    (:class:`~drake_cable.systems.cable_actuation.CableActuation`, a Python LeafSystem evaluated
    at every integrator stage) between the recorded actuation a = [f; τ] (a constant source set
    to each tick's a, which holds it over the whole period as the controller's state does, its
    last stage included) and the plant: the run's arithmetic, so its ``ends`` are the run's next
    states bit for bit, and its time less the bare plant's is what the cable force system costs
    a run."""
    return _replay(built, trace, with_cables=True)


def time_bare_plant(built, trace: dict) -> float:
    """Seconds of :func:`replay_bare_plant` (NaN for a run of fewer than two ticks)."""
    if len(trace["t"]) < 2:
        return float("nan")
    return replay_bare_plant(built, trace)[0]


def time_plant_with_cables(built, trace: dict) -> float:
    """Seconds of :func:`replay_plant_with_cables` (NaN for a run of fewer than two ticks)."""
    if len(trace["t"]) < 2:
        return float("nan")
    return replay_plant_with_cables(built, trace)[0]
