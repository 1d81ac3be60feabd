"""The forward-dynamics command generation of hardware mode, alone (no systems framework)."""

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_cable.control.length_command import (
    clip_actuation,
    forward_dynamics_acceleration,
    forward_dynamics_step,
    length_command,
    limit_lengths,
)
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.systems.robot_plant import add_cable_robot

Q0 = np.array([0.08, 0.0, 0.0, -0.2])


def drake_rollout(robot, q, v, a, duration):
    """(q, v) after ``duration`` under constant ``a`` on the simulated plant (RK3, error control)."""
    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot)
    source = builder.AddSystem(ConstantVectorSource(a))
    builder.Connect(source.get_output_port(), systems.actuation.GetInputPort("actuation"))
    simulator = Simulator(builder.Build())
    ApplySimulatorConfig(
        SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-10, use_error_control=True), simulator
    )
    context = simulator.get_mutable_context()
    pc = systems.plant.GetMyMutableContextFromRoot(context)
    systems.plant.SetPositions(pc, robot.info.to_drake_q(q))
    systems.plant.SetVelocities(pc, robot.info.to_drake_v(v))
    simulator.AdvanceTo(duration)
    return (
        robot.info.from_drake_q(systems.plant.GetPositions(pc)),
        robot.info.from_drake_v(systems.plant.GetVelocities(pc)),
    )


def test_static_actuation_keeps_the_arm_at_rest(robots):
    robot = robots["bmarm"]
    a0 = minimum_norm_actuation(robot, Q0)
    np.testing.assert_allclose(forward_dynamics_acceleration(robot, Q0, np.zeros(4), a0), 0.0, atol=1e-7)
    q1, v1 = forward_dynamics_step(robot, Q0, np.zeros(4), a0, 0.005)
    np.testing.assert_allclose(q1, Q0, atol=1e-10)
    command = length_command(
        robot, Q0, np.zeros(4), a0, 0.005, previous_lengths=robot.cable_lengths(Q0), max_length_rate=0.5
    )
    np.testing.assert_allclose(command.lengths, robot.cable_lengths(Q0), atol=1e-10)
    np.testing.assert_allclose(command.tensions, a0)
    assert command.efforts.shape == (0,) and not command.limited


@pytest.mark.parametrize("name", ["bmarm", "fastkit_planar"])
def test_rk4_step_matches_the_drake_plant(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(3)
    q = robot.q_initial + 0.02 * rng.standard_normal(robot.n)
    v = 0.3 * rng.standard_normal(robot.n)
    a_min, a_max = robot.actuation_bounds()
    lo = np.where(np.isfinite(a_min), a_min, -5.0)
    hi = np.where(np.isfinite(a_max), a_max, 5.0)
    a = lo + (hi - lo) * rng.random(robot.m + robot.p) * 0.5
    q_ref, v_ref = drake_rollout(robot, q, v, a, 0.005)
    q1, v1 = forward_dynamics_step(robot, q, v, a, 0.005, substeps=8)
    assert np.abs(q1 - q).max() > 1e-4  # it moved
    np.testing.assert_allclose(q1, q_ref, atol=1e-9)  # same equations of motion, signs and order
    np.testing.assert_allclose(v1, v_ref, atol=1e-6)
    q2, _ = forward_dynamics_step(robot, q, v, a, 0.005, substeps=2)  # the default: 0.1 µrad-level
    np.testing.assert_allclose(q2, q_ref, atol=3e-7)


def test_rk4_is_fourth_order(robots):
    robot = robots["bmarm"]
    a = np.array([30.0, 10.0, 10.0, 30.0, 40.0, 10.0])
    v = np.array([0.5, -0.3, 0.2, 1.0])
    exact, _ = forward_dynamics_step(robot, Q0, v, a, 0.02, substeps=128)
    e1 = np.abs(forward_dynamics_step(robot, Q0, v, a, 0.02, substeps=4)[0] - exact).max()
    e2 = np.abs(forward_dynamics_step(robot, Q0, v, a, 0.02, substeps=8)[0] - exact).max()
    assert 8.0 < e1 / e2 < 40.0  # 2⁴ = 16


def test_rate_limit_and_actuation_bounds():
    lengths, limited = limit_lengths([1.0, 2.0, 3.0], [1.001, 2.0, 2.9], 0.002)
    np.testing.assert_allclose(lengths, [1.0, 2.0, 2.902])
    assert limited
    assert not limit_lengths([1.0], [1.001], 0.002)[1]
    a, clipped = clip_actuation(
        [5.0, 100.0, np.nan, 1.0], np.array([10.0, 10.0, 10.0, -np.inf]), np.full(4, 80.0)
    )
    np.testing.assert_array_equal(a, [10.0, 80.0, 10.0, 1.0])
    assert clipped
    assert not clip_actuation([20.0], np.array([10.0]), np.array([80.0]))[1]


def test_length_command_is_rate_limited_and_clipped(robots):
    robot = robots["bmarm"]
    a = np.array([80.0, 10.0, 10.0, 80.0, 200.0, 10.0])  # c5 above its 80 N bound: clipped
    previous = robot.cable_lengths(Q0)
    free = length_command(robot, Q0, np.zeros(4), a, 0.005, previous_lengths=previous, max_length_rate=10.0)
    assert free.tensions[4] == 80.0 and free.limited
    slow = length_command(robot, Q0, np.zeros(4), a, 0.005, previous_lengths=previous, max_length_rate=1e-3)
    step = np.abs(slow.lengths - previous)
    assert step.max() <= 1e-3 * 0.005 + 1e-15
    assert np.abs(free.lengths - previous).max() > 1e-3 * 0.005  # the limit did bind
    np.testing.assert_allclose(free.lengths, robot.cable_lengths(free.q_next))
