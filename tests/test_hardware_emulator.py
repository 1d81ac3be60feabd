"""The emulated arm, stepped by hand (``advance_to``, ``lockstep_advance``) over an in-process
memq:// link or a pty: rest, winch lag, tension law, commands, hold, fault injection, the physics
against Drake's discrete plant, the compiled status frames and the real-time speculation."""

import dataclasses
import math

import numpy as np
import pytest

from drake_cable.config.hardware import EmulatorConfig, HardwareConfig
from drake_cable.emulator.arm import ArmEmulator
from drake_cable.emulator.physics import winch_tensions
from drake_cable.hardware.links import memq_link, pty_link
from drake_cable.hardware.messages import FAULT_TENSION_LIMIT, CableCommand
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

    emulator, controller = make(stop_after=0.01)  # counted from the first command
    emulator.advance_to(0.02)
    emulator.send_status()
    controller.send(command(emulator, 0, emulator.robot.cable_lengths(Q0)))
    emulator.advance_to(0.025)
    emulator.send_status()
    emulator.advance_to(0.04)
    emulator.send_status()
    assert [s.command_seq for s in controller.receive()] == [-1, 0]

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
    np.testing.assert_allclose(emulator.physics.command[2 * robot.m :], efforts)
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
        emulator.physics.v = np.full(emulator.robot.n, 0.5)
        emulator.advance_to(0.05)
        speeds.append(np.abs(emulator.physics.v).max())
    assert speeds[1] < 0.8 * speeds[0]


def test_the_step_is_drakes_discrete_plant():
    """The lean step (semi-implicit Euler, cable forces at the step's start) against Drake's
    discrete MultibodyPlant driven by the same generalized force, over 200 steps of a moving arm."""
    from pydrake.systems.analysis import Simulator

    from drake_cable.model.robot import load_robot as load

    for name in ("bmarm", "fastkit_planar"):
        robot = load(name)
        oracle = load(name, time_step=1e-3)
        emulator, _ = make(name, robot.q_initial)
        ph = emulator.physics
        plant = oracle.plant
        simulator = Simulator(plant)
        ctx = simulator.get_mutable_context()
        rng = np.random.default_rng(1)
        ph.v = rng.normal(0.0, 0.3, robot.n)
        command = ph.command.copy()
        command[: robot.m] += rng.normal(0.0, 1e-3, robot.m)  # pull the winches somewhere
        ph.set_command(command)
        plant.SetPositions(ctx, robot.info.to_drake_q(ph.q))
        plant.SetVelocities(ctx, robot.info.to_drake_v(ph.v))
        simulator.Initialize()
        for k in range(200):
            _, L, f, _ = ph._forces()
            tau = -L.T @ f
            tau[robot.actuated_coordinates] += command[2 * robot.m :]
            plant.get_applied_generalized_force_input_port().FixValue(ctx, robot.info.to_drake_v(tau))
            simulator.AdvanceTo((k + 1) * 1e-3)
            ph.step()
            x = plant.GetPositions(ctx)
            np.testing.assert_allclose(ph.q, robot.info.from_drake_q(x), atol=1e-9, rtol=0)
        assert np.abs(ph.q - robot.q_initial).max() > 1e-3  # it moved


def test_compiled_status_frames_are_the_protocols_bytes():
    from drake_cable.emulator.status_frame import encode_status_frame, status_frame_size
    from drake_cable.hardware.messages import ArmStatus
    from drake_cable.hardware.serial_framing import encode_frame

    rng = np.random.default_rng(0)
    for trial in range(100):
        m, p, has = int(rng.integers(1, 9)), int(rng.integers(0, 5)), bool(trial % 3)
        lengths, joints = rng.uniform(0, 2, m), rng.uniform(-3, 3, p)
        tensions = rng.uniform(0, 100, m) if has else None
        res_l, res_j = (0.0, 0.0) if trial % 2 else (1e-5, 1e-4)
        ints = dict(utime=int(rng.integers(-(2**40), 2**40)), seq=int(rng.integers(0, 2**40)))
        ints |= dict(command_seq=int(rng.integers(-1, 2**40)), fault=int(rng.integers(0, 8)))
        buffer = np.zeros(status_frame_size(m, p, has), dtype=np.uint8)
        n = encode_status_frame(
            buffer, lengths=lengths, length_resolution=res_l, joint_positions=joints,
            joint_resolution=res_j, tensions=tensions, **ints,
        )  # fmt: skip

        def quant(x, r):
            return x if r <= 0 else np.round(x / r) * r

        expected = encode_frame(
            ArmStatus(
                lengths=quant(lengths, res_l), joint_positions=quant(joints, res_j), tensions=tensions, **ints
            )
        )
        assert bytes(buffer[:n]) == expected


def test_lockstep_advance_applies_commands_at_their_time_and_reports_the_status_at_t():
    controller, arm = memq_link(HardwareConfig())
    emulator = ArmEmulator(load_robot("bmarm"), arm, EmulatorConfig(length_resolution=0.0), q_initial=Q0)
    seq0 = emulator.lockstep_advance(0.0)
    statuses = controller.receive()
    assert [s.utime for s in statuses] == [0, 0] and statuses[-1].seq == seq0  # regular + the one at t
    target = emulator.robot.cable_lengths(Q0) + 1e-3
    controller.send(command(emulator, 0, target))
    controller.send(dataclasses.replace(command(emulator, 1, target), utime=3_000))  # at 3 ms
    seq = emulator.lockstep_advance(0.0045, command_seq=1)
    statuses = controller.receive()
    assert [s.utime for s in statuses] == [1000, 2000, 3000, 4000, 4000]
    assert [s.command_seq for s in statuses] == [0, 0, 1, 1, 1]  # command 1 applied at 3 ms, first
    assert statuses[-1].seq == seq and emulator.time == pytest.approx(0.004)
    emulator.stop()
    assert emulator.lockstep_advance(0.01) is None  # a stopped arm does not answer


def test_real_time_speculation_gives_the_step_by_step_states():
    """Simulating ahead and redoing the steps after a command changes nothing: the states at the
    status times equal a plain step-by-step run with the command applied at the same step."""
    e1, _ = make(length_resolution=0.0)
    e2, _ = make(length_resolution=0.0)
    target = e1.robot.cable_lengths(Q0) + np.array([1e-3, 0, 0, 0, 0, 0])
    new = np.concatenate([target, e1.physics.command[e1.robot.m :]])
    # e1: the real-time bookkeeping (ahead, then a command at step 7, rewind, ahead again)
    e1._future = {}
    for k in range(15):
        e1._k_now = k
        e1._simulate_ahead(k)
        if k == 7:
            e1._rewind()
            e1.physics.set_command(new)
            e1._simulate_ahead(k)
    e1.physics.restore(e1._future[14][0])
    # e2: step by step
    for k in range(14):
        if k == 7:
            e2.physics.set_command(new)
        e2.physics.step()
    np.testing.assert_array_equal(e1.physics.q, e2.physics.q)
    np.testing.assert_array_equal(e1.physics.winch, e2.physics.winch)


def test_serial_statuses_take_the_compiled_path():
    controller, arm, _ = pty_link(HardwareConfig())
    try:
        emulator = ArmEmulator(load_robot("bmarm"), arm, EmulatorConfig(), q_initial=Q0)
        seq = emulator.lockstep_advance(0.003)
        deadline = 200
        got = []
        while deadline and not (got and got[-1].seq == seq):
            got += controller.receive()
            deadline -= 1
            import time

            time.sleep(0.005)
        assert [s.utime for s in got] == [0, 1000, 2000, 3000, 3000]
        assert controller.frames_rejected == 0
        np.testing.assert_allclose(got[0].lengths, emulator.robot.cable_lengths(Q0), atol=1e-5)
    finally:
        controller.close()
        arm.close()
