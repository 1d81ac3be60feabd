"""`HardwareInterface` alone, with a scripted transport and no threads: event timing, status
selection, the watchdog, hold commands, limits and the outputs the estimator is wired to."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_cable.config.hardware import HardwareConfig
from drake_cable.hardware.messages import ArmStatus
from drake_cable.hardware.serial_framing import REJECT_REASONS
from drake_cable.hardware.transport import Transport
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.systems.hardware_interface import HARDWARE_STATUS_FIELDS, HardwareInterface, HardwareStatus
from drake_cable.systems.sensors import CableLengthSensor, JointEncoders

PERIOD = 0.005
Q0 = np.array([0.08, 0.0, 0.0, -0.2])


class ScriptedTransport(Transport):
    """The controller end of a link whose arm is the test: ``inbox`` is what the next
    ``receive()`` returns, ``sent`` what was sent."""

    def __init__(self):
        super().__init__("controller")
        self.inbox = []
        self.sent = []
        self.bad_frames = 0

    def send(self, msg):
        self._check_send(msg)
        self.sent.append(msg)

    def receive(self):
        out, self.inbox = self.inbox, []
        return out

    def close(self):
        self._closed = True

    @property
    def rejected(self):
        counts = dict.fromkeys(REJECT_REASONS, 0)
        counts["crc"] = self.bad_frames
        return counts


def status(robot, seq, lengths=None, command_seq=-1, tensions=None, joints=None):
    return ArmStatus(
        utime=seq,
        seq=seq,
        command_seq=command_seq,
        lengths=robot.cable_lengths(Q0) if lengths is None else lengths,
        joint_positions=np.zeros(robot.p) if joints is None else joints,
        tensions=tensions,
    )


class Rig:
    """The interface with fixed ``actuation`` and ``state_estimate`` inputs, stepped by hand."""

    def __init__(self, robot, q0, config=None, a=None):
        self.robot = robot
        self.transport = ScriptedTransport()
        self.config = config or HardwareConfig()
        self.hw = HardwareInterface(robot, self.transport, PERIOD, self.config, q_initial=q0)
        self.simulator = Simulator(self.hw)
        self.context = self.simulator.get_mutable_context()
        self.a = minimum_norm_actuation(robot, q0) if a is None else a
        self.hw.GetInputPort("actuation").FixValue(self.context, self.a)
        self.hw.GetInputPort("state_estimate").FixValue(self.context, np.concatenate([q0, np.zeros(robot.n)]))
        self.simulator.Initialize()

    def advance(self, t):
        self.simulator.AdvanceTo(t)

    def out(self, name):
        return self.hw.GetOutputPort(name).Eval(self.context).copy()

    def status(self, name):
        return getattr(HardwareStatus(self.out("status")), name)


@pytest.fixture
def rig(robots):
    return Rig(robots["bmarm"], Q0)


def test_ports_match_the_simulated_sensors(robots):
    for name in ("bmarm", "fastkit_planar"):
        robot = robots[name]
        hw = Rig(robot, robot.q_initial).hw
        sensor = CableLengthSensor(robot)
        encoders = JointEncoders(robot)
        assert hw.GetOutputPort("lengths").size() == sensor.GetOutputPort("lengths").size() == robot.m
        assert hw.GetOutputPort("encoders").size() == encoders.GetOutputPort("encoders").size() == robot.p
        assert hw.GetOutputPort("tensions").size() == robot.m
        assert hw.GetOutputPort("status").size() == len(HARDWARE_STATUS_FIELDS)
        assert hw.GetInputPort("actuation").size() == robot.m + robot.p
        assert hw.GetInputPort("state_estimate").size() == 2 * robot.n


def test_commands_are_sent_after_each_tick_from_the_forward_dynamics(rig):
    robot = rig.robot
    rig.advance(3 * PERIOD)
    sent = rig.transport.sent
    assert [c.seq for c in sent] == [0, 1, 2]
    # the send event runs send_delay after each tick t_k = k T (utime = controller clock [µs])
    assert [c.utime for c in sent] == [round((k * PERIOD + rig.config.send_delay) * 1e6) for k in range(3)]
    for cmd in sent:
        assert not cmd.hold
        np.testing.assert_allclose(cmd.lengths, robot.cable_lengths(Q0), atol=1e-10)  # at rest
        np.testing.assert_allclose(cmd.tensions, rig.a)
    np.testing.assert_allclose(rig.out("commanded_lengths"), sent[-1].lengths)
    assert rig.status("command_seq") == 2


def test_the_receive_event_takes_the_newest_valid_status_before_the_tick(rig):
    robot = rig.robot
    lead = rig.config.receive_lead
    l1 = robot.cable_lengths(Q0) + 1e-3
    rig.transport.inbox = [status(robot, 5, l1, command_seq=0, tensions=np.full(6, 20.0))]
    rig.advance(PERIOD - lead / 2)  # the receive event at t_1 − lead has run
    np.testing.assert_allclose(rig.out("lengths"), l1)
    np.testing.assert_allclose(rig.out("tensions"), 20.0)
    assert rig.status("status_seq") == 5 and rig.status("acknowledged_seq") == 0
    # a status arriving between t_1 − lead and t_1 waits for the next receive event
    l2 = l1 + 1e-3
    rig.transport.inbox = [status(robot, 6, l2)]
    rig.advance(PERIOD)
    np.testing.assert_allclose(rig.out("lengths"), l1)
    rig.advance(2 * PERIOD - lead / 2)
    np.testing.assert_allclose(rig.out("lengths"), l2)
    assert np.isnan(rig.out("tensions")).all()  # this status had no load cells
    # stale, duplicate and wrongly sized statuses are rejected and counted; the newest valid wins
    l3 = l2 + 1e-3
    rig.transport.inbox = [
        status(robot, 4, l1),  # out of order
        status(robot, 8, l3),
        status(robot, 8, l1),  # duplicate
        ArmStatus(0, 9, 0, np.ones(3), np.zeros(0), None),  # 3 cables
        status(robot, 7, l1),  # older than 8
    ]
    rig.transport.bad_frames = 2
    rig.advance(3 * PERIOD - lead / 2)
    np.testing.assert_allclose(rig.out("lengths"), l3)
    assert rig.status("status_seq") == 8
    assert rig.status("statuses_rejected") == 4
    assert rig.status("frames_rejected") == 2
    assert rig.status("periods_since_status") == 0


def test_the_watchdog_trips_and_hold_commands_follow(rig):
    robot = rig.robot
    lead = rig.config.receive_lead
    N = rig.config.watchdog_periods
    rig.transport.inbox = [status(robot, 0)]
    rig.advance(PERIOD - lead / 2)
    assert rig.status("connected") == 1 and rig.status("periods_since_status") == 0
    rig.advance((N - 1) * PERIOD + PERIOD - lead / 2)  # N − 1 receive events without a status
    assert rig.status("periods_since_status") == N - 1 and rig.status("watchdog") == 0
    assert not any(c.hold for c in rig.transport.sent)
    rig.advance((N + 1) * PERIOD - lead / 2)
    assert rig.status("watchdog") == 1
    last = rig.transport.sent[-1].lengths
    sent_before = len(rig.transport.sent)
    rig.transport.inbox = [status(robot, 1)]  # latched: a late status does not clear it
    rig.advance((N + 3) * PERIOD)
    assert rig.status("watchdog") == 1
    holds = rig.transport.sent[sent_before:]
    assert len(holds) == 2 and all(c.hold for c in holds)
    for c in holds:
        np.testing.assert_array_equal(c.lengths, last)
    assert rig.status("hold_commands") == 2


def test_send_hold_and_limits(robots):
    robot = robots["bmarm"]
    config = HardwareConfig(max_length_rate=1e-3)
    a = np.array([80.0, 10.0, 10.0, 80.0, 80.0, 10.0])  # far from equilibrium: the arm would move fast
    r = Rig(robot, Q0, config, a)
    r.advance(4 * PERIOD)
    lengths = np.array([c.lengths for c in r.transport.sent])
    steps = np.abs(np.diff(np.vstack([robot.cable_lengths(Q0), lengths]), axis=0))
    assert steps.max() <= 1e-3 * PERIOD + 1e-15
    assert r.status("commands_limited") == len(lengths)
    hw_context = r.hw.GetMyMutableContextFromRoot(r.context)
    r.hw.send_hold(hw_context)
    hold = r.transport.sent[-1]
    assert hold.hold and hold.seq == len(lengths)
    np.testing.assert_array_equal(hold.lengths, lengths[-1])


def test_joint_encoders_come_from_the_status(robots):
    robot = robots["fastkit_planar"]
    r = Rig(robot, robot.q_initial)
    joints = np.array([0.1, -0.2, 0.3, 0.05])
    r.transport.inbox = [status(robot, 0, robot.cable_lengths(robot.q_initial), joints=joints)]
    r.advance(PERIOD)
    np.testing.assert_allclose(r.out("encoders"), joints)  # known = actuated coordinates, same order
    assert len(r.transport.sent[0].efforts) == robot.p


def test_bad_arguments_are_named(robots):
    robot = robots["bmarm"]
    with pytest.raises(ValueError, match="controller side"):
        transport = ScriptedTransport()
        transport.role = "arm"
        HardwareInterface(robot, transport, PERIOD, HardwareConfig(), q_initial=Q0)
    with pytest.raises(ValueError, match="receive_lead"):
        HardwareInterface(robot, ScriptedTransport(), 0.001, HardwareConfig(), q_initial=Q0)
    with pytest.raises(ValueError, match="not directly actuated"):
        HardwareInterface(robot, ScriptedTransport(), PERIOD, HardwareConfig(), q_initial=Q0, known=[0])


def test_status_age_is_estimated_from_the_arm_clock(robots):
    robot = robots["bmarm"]
    r = Rig(robot, Q0)
    now = [100.0]
    r.hw.clock = lambda: now[0]
    assert np.isnan(r.status("measurement_age"))
    # the first status arrives 1 ms after it was sampled at arm time 5.000 s: offset 94.999 s
    r.transport.inbox = [ArmStatus(5_000_000, 0, -1, robot.cable_lengths(Q0), np.zeros(0), None)]
    now[0] = 100.001
    r.advance(PERIOD - 0.0004)
    lead = r.config.receive_lead
    assert r.status("measurement_age") == pytest.approx(lead, abs=1e-9)  # least-delayed so far
    # a status sampled 3 ms before it arrives, 2 ms later on the arm's clock
    r.transport.inbox = [ArmStatus(5_002_000, 1, -1, robot.cable_lengths(Q0), np.zeros(0), None)]
    now[0] = 100.006
    r.advance(2 * PERIOD - 0.0004)
    assert r.status("measurement_age") == pytest.approx(0.003 + lead, abs=1e-9)


class ScriptedClock:
    """A lock-step clock whose arm is the test: each advance queues one status at the asked
    time (seq counting up) on ``transport``."""

    def __init__(self, robot, transport):
        self.robot, self.transport = robot, transport
        self.calls = []
        self.seq = 0
        self.lost = False
        self.error = None

    def advance(self, t, command_seq):
        self.calls.append((round(t, 9), command_seq))
        if self.lost:
            return None
        self.transport.inbox.append(
            ArmStatus(round(t * 1e6), self.seq, command_seq, self.robot.cable_lengths(Q0), np.zeros(0), None)
        )
        self.seq += 1
        return self.seq - 1

    def close(self):
        pass


def test_lockstep_receive_advances_the_arm_and_reads_its_status(robots):
    robot = robots["bmarm"]
    transport = ScriptedTransport()
    clock = ScriptedClock(robot, transport)
    hw = HardwareInterface(robot, transport, PERIOD, HardwareConfig(), q_initial=Q0, clock=clock)
    simulator = Simulator(hw)
    context = simulator.get_mutable_context()
    a = minimum_norm_actuation(robot, Q0)
    hw.GetInputPort("actuation").FixValue(context, a)
    hw.GetInputPort("state_estimate").FixValue(context, np.concatenate([Q0, np.zeros(robot.n)]))
    assert hw.lockstep and hw.connect(context)
    simulator.Initialize()
    simulator.AdvanceTo(3 * PERIOD)
    lead = HardwareConfig().receive_lead
    # connect at 0 (no command yet), then each receive event after the previous tick's command
    expected = [(0.0, -1)] + [(round((k + 1) * PERIOD - lead, 9), k) for k in range(3)]
    assert clock.calls == expected
    status = hw.status(context)
    assert status.status_seq == 3 and status.periods_since_status == 0
    # latencies and send times are in the diagram's time: 0 jitter, latency = the arm's answer time
    np.testing.assert_allclose(np.diff(hw.timing.send_times), PERIOD, atol=1e-12)
    np.testing.assert_allclose(hw.timing.latencies, PERIOD - lead - hw.config.send_delay, atol=1e-9)
    clock.lost = True  # the arm stops answering: periods without a status, no wait
    simulator.AdvanceTo(6 * PERIOD)
    assert hw.status(context).periods_since_status == 3


def test_deadline_overruns_are_measured_against_the_anchor():
    from drake_cable.systems.hardware_timing import HardwareTiming

    timing = HardwareTiming()
    timing.anchor = 100.0
    timing.tick_starts = [0.0, 0.005, 0.010]
    timing.send_done = [100.0011, 100.0112, 100.0149]  # the second ends 1.2 ms after its period
    np.testing.assert_allclose(timing.deadline_overruns(0.005), [-0.0039, 0.0012, -0.0001], atol=1e-12)
