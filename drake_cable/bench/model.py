"""``bench model``: one control tick's model terms (``CableRobot.tick_terms``), one evaluation of
the cable force system in both force modes, and one 1 ms RK2 plant step with its cable system."""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_cable.bench.timing import stats_us, time_calls
from drake_cable.model.robot import load_robot
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.systems.cable_actuation import CableActuation
from drake_cable.systems.robot_plant import add_cable_robot

ROBOTS = ("bmarm", "spiderarm", "fastkit_planar")


def _random_states(robot, count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = robot.q_initial + 0.02 * rng.standard_normal((count, robot.n))
    v = 0.1 * rng.standard_normal((count, robot.n))
    return q, v


def bench_model(robots=ROBOTS, repeats: int = 2000) -> list[dict]:
    """Time one control tick's model terms (``CableRobot.tick_terms``) and one evaluation of
    the cable force system in both force modes, per robot, at distinct random states."""

    rows = []
    for name in robots:
        robot = load_robot(name)
        q, v = _random_states(robot, repeats + 50)
        tick = time_calls(lambda i: robot.tick_terms(q[i], v[i]), repeats)
        row = {"robot": name, "tick_terms": stats_us(tick)}
        a = np.concatenate([np.full(robot.m, 20.0), np.zeros(robot.p)])
        for mode in ("spatial", "generalized"):
            system = CableActuation(robot, force_mode=mode)
            ctx = system.CreateDefaultContext()
            system.GetInputPort("actuation").FixValue(ctx, a)
            state_port = system.GetInputPort("plant_state")
            out = system.GetOutputPort("spatial_forces" if mode == "spatial" else "generalized_forces")
            x = np.hstack([q, v])

            def call(i, ctx=ctx, state_port=state_port, out=out):
                state_port.FixValue(ctx, x[i])
                out.Eval(ctx)

            row[f"cable_force_{mode}"] = stats_us(time_calls(call, repeats))
        for mode in ("spatial", "generalized"):
            row[f"plant_step_{mode}"] = stats_us(
                _plant_step_times(robot, mode, chunks=max(repeats // 100, 5))
            )
        rows.append(row)
    return rows


def _plant_step_times(robot, force_mode: str, chunks: int, steps: int = 100) -> np.ndarray:
    """Seconds per 1 ms RK2 step of the simulated plant with its cable system (the scenarios'
    integration), held at the static actuation of q_initial: ``chunks`` samples, each the
    mean over ``steps`` steps."""

    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot, force_mode=force_mode)
    source = builder.AddSystem(ConstantVectorSource(minimum_norm_actuation(robot, robot.q_initial)))
    builder.Connect(source.get_output_port(), systems.actuation.GetInputPort("actuation"))
    simulator = Simulator(builder.Build())
    config = SimulatorConfig(integration_scheme="runge_kutta2", max_step_size=1e-3, use_error_control=False)
    ApplySimulatorConfig(config, simulator)
    plant_context = systems.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    systems.plant.SetPositions(plant_context, robot.info.to_drake_q(robot.q_initial))
    simulator.Initialize()
    simulator.AdvanceTo(0.05)  # warm-up
    out = np.empty(chunks)
    for i in range(chunks):
        t_end = simulator.get_context().get_time() + steps * 1e-3
        t0 = time.perf_counter()
        simulator.AdvanceTo(t_end)
        out[i] = (time.perf_counter() - t0) / steps
    return out
