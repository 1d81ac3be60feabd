"""The emulated arm, stepped by hand (``advance_to``) over an in-process memq:// link: rest, winch
lag, tension law, commands, hold, fault injection."""

import dataclasses
import math

import numpy as np
import pytest

from drake_cable.hardware.config import EmulatorConfig, HardwareConfig
from drake_cable.hardware.emulator import ArmEmulator, winch_tensions
from drake_cable.hardware.messages import FAULT_TENSION_LIMIT, CableCommand
from drake_cable.hardware.station import memq_link
from drake_cable.model.robot import load_robot
from drake_cable.model.statics import minimum_norm_actuation

Q0 = np.array([0.08, 0.0, 0.0, -0.2])


def make(robot="bmarm", q0=Q0, **changes):
    controller, arm = memq_link(HardwareConfig())
    emulator = ArmEmulator(
        load_robot(robot), arm, dataclasses.replace(EmulatorConfig(), **changes), q_initial=q0
    )
    return emulator, controller


def command(emulator, seq, lengths, tensions=None, efforts=None, hold=False):
    robot = emulator.robot
    a0 = minimum_norm_actuation(robot, emulator.q_initial)
    return CableCommand(
        utime=0,
        seq=seq,
        lengths=lengths,
        tensions=a0[: robot.m] if tensions is None else tensions,
        efforts=a0[robot.m :] if efforts is None else efforts,
        hold=hold,
    )


def test_tension_law():
    f = winch_tensions(
        lengths=[1.0, 1.0, 1.0, 1.0],
        length_rates=[0.0, 0.1, 0.0, 0.0],
        winch_lengths=[0.999, 1.0, 1.002, 0.9],
        winch_rates=[0.0, 0.0, 0.0, 0.0],
        feed_forward=[10.0, 10.0, 10.0, 10.0],
        stiffness=2e4,
        damping=100.0,
        limit=200.0,
    )
    np.testing.assert_allclose(f, [30.0, 20.0, 0.0, 200.0])  # stretch, damping, slack, limit


def test_the_arm_rests_at_q_initial_and_reports_quantised_encoders():
    emulator, controller = make()
    emulator.advance_to(0.3)
    assert abs(emulator.time - 0.3) < 1e-12
    assert np.abs(emulator.q - Q0).max() < 1e-6
    emulator.send_status()
    (st,) = controller.receive()
    assert st.seq == 0 and st.command_seq == -1 and st.fault == 0
    l0 = emulator.robot.cable_lengths(Q0)
    assert np.abs(st.lengths - l0).max() <= 0.5e-5 + 1e-12
    np.testing.assert_allclose(st.lengths / 1e-5, np.round(st.lengths / 1e-5), atol=1e-6)
    np.testing.assert_allclose(st.tensions, minimum_norm_actuation(emulator.robot, Q0), atol=1e-3)
    assert st.utime == 300_000


def test_winches_follow_commands_with_a_first_order_lag():
    emulator, controller = make(length_resolution=0.0)
    l0 = emulator.robot.cable_lengths(Q0)
    target = l0 + np.array([2e-3, 0, 0, 2e-3, 0, 0])
    controller.send(command(emulator, 0, target))
    emulator.advance_to(0.0)  # applied before the first step
    tau = emulator.config.winch_time_constant
    emulator.advance_to(tau)
    emulator.send_status()
    (st,) = controller.receive()
    assert st.command_seq == 0
    steps = round(tau / emulator.config.time_step)
    np.testing.assert_allclose(st.lengths, target + (l0 - target) * math.exp(-steps * 1e-3 / tau), atol=1e-12)
    # the tensions follow from the stretch: cables 1 and 4 were paid out, so they slacken first
    f = st.tensions
    a0 = minimum_norm_actuation(emulator.robot, Q0)
    assert f[0] < a0[0] and f[3] < a0[3]


def test_hold_freezes_the_winches_and_stale_commands_are_rejected():
    emulator, controller = make(length_resolution=0.0)
    l0 = emulator.robot.cable_lengths(Q0)
    target = l0 + 2e-3
    controller.send(command(emulator, 3, target))
    emulator.advance_to(0.002)
    controller.send(command(emulator, 4, target, hold=True))
    emulator.advance_to(0.003)
    emulator.send_status()
    held = controller.receive()[-1].lengths
    controller.send(command(emulator, 2, l0))  # stale: ignored
    emulator.advance_to(0.05)
    emulator.send_status()
    st = controller.receive()[-1]
    np.testing.assert_allclose(st.lengths, held, atol=1e-15)  # frozen since the hold
    assert np.abs(held - l0).max() < 2e-3 * 0.9  # stopped short of the target
    assert st.command_seq == 4
    assert emulator.stats.hold_commands == 1 and emulator.stats.commands_rejected == 1


def test_the_arm_watchdog_holds_without_commands():
    emulator, controller = make(length_resolution=0.0, command_timeout=0.01)
    target = emulator.robot.cable_lengths(Q0) + 2e-3
    controller.send(command(emulator, 0, target))
    emulator.advance_to(0.001)
    emulator.advance_to(0.02)  # > command_timeout after the command: hold
    emulator.send_status()
    a = controller.receive()[-1].lengths
    emulator.advance_to(0.05)
    emulator.send_status()
    np.testing.assert_allclose(controller.receive()[-1].lengths, a, atol=1e-15)
    assert emulator.stats.watchdog_holds == 1


def test_fault_injection():
    emulator, controller = make(drop_probability=1.0)
    for _ in range(5):
        emulator.send_status()
    assert controller.receive() == [] and emulator.stats.statuses_dropped == 5

    emulator, controller = make(stop_after=0.01)
    emulator.send_status()
    emulator.advance_to(0.02)
    emulator.send_status()
    assert len(controller.receive()) == 1

    emulator, controller = make(corrupt_probability=1.0)  # LCM: truncated messages
    for _ in range(4):
        emulator.send_status()
    assert controller.receive() == []
    assert controller.rejected["payload"] == 4 and emulator.stats.statuses_corrupted == 4

    emulator, controller = make(added_delay=0.01)
    emulator.send_status()
    assert controller.receive() == []
    emulator.advance_to(0.01)
    emulator.send_status()
    assert [st.seq for st in controller.receive()] == [0]


def test_load_cells_off_and_tension_limit():
    emulator, controller = make(load_cells=False)
    emulator.send_status()
    assert controller.receive()[0].tensions is None
    emulator, controller = make(tension_limit=12.0)  # below some static tensions: limit hit
    emulator.advance_to(0.001)
    emulator.send_status()
    st = controller.receive()[0]
    assert st.fault == FAULT_TENSION_LIMIT and st.tensions.max() == pytest.approx(12.0)


def test_hybrid_arm_applies_efforts_and_reports_joint_encoders():
    robot = load_robot("fastkit_planar")
    emulator, controller = make("fastkit_planar", robot.q_initial, joint_resolution=0.0)
    a0 = minimum_norm_actuation(robot, robot.q_initial)
    efforts = a0[robot.m :] + np.array([0.0, 0.0, 0.0, 5.0])
    controller.send(command(emulator, 0, robot.cable_lengths(robot.q_initial), efforts=efforts))
    emulator.advance_to(0.0)
    a = emulator.winches.GetOutputPort("actuation").Eval(
        emulator.winches.GetMyContextFromRoot(emulator._context)
    )
    np.testing.assert_allclose(a[robot.m :], efforts)
    emulator.advance_to(0.05)
    emulator.send_status()
    st = controller.receive()[-1]
    q = emulator.q
    np.testing.assert_allclose(st.joint_positions, q[robot.actuated_coordinates])
    assert abs(q[robot.actuated_coordinates[3]] - robot.q_initial[robot.actuated_coordinates[3]]) > 1e-5


def test_joint_friction_damps_motion():
    speeds = []
    for friction in (0.0, 0.5):
        emulator, _ = make(joint_friction=friction)
        plant, ctx = emulator.plant, emulator._plant_context
        plant.SetVelocities(ctx, np.full(plant.num_velocities(), 0.5))
        emulator.advance_to(0.05)
        speeds.append(np.abs(plant.GetVelocities(ctx)).max())
    assert speeds[1] < 0.8 * speeds[0]
