"""Transports: LCM through an in-process memq:// DrakeLcm, serial through a pseudo-terminal and loop://.

No network traffic: every DrakeLcm gets the explicit URL "memq://", serial links are ptys or loop://.
"""

import os
import struct
import time

import numpy as np
import pytest
import serial
from pydrake.lcm import DrakeLcm

from drake_cable.hardware import (
    ArmStatus,
    CableCommand,
    FdPort,
    LcmTransport,
    SerialTransport,
    Transport,
    encode_frame,
    open_pty_pair,
    open_serial_transport,
    status_to_lcm,
)
from drake_cable.hardware.lcmtypes import cable_command_t


@pytest.fixture(autouse=True)
def _no_network_lcm(monkeypatch):
    """Any DrakeLcm URL other than memq:// raises inside these tests."""
    monkeypatch.setenv("DRAKE_ALLOW_NETWORK", "0")


def make_command(seq=0, m=8, p=6):
    return CableCommand(
        utime=1000 + 5000 * seq,
        seq=seq,
        lengths=np.linspace(0.5, 1.2, m) + 1e-3 * seq,
        tensions=np.full(m, 20.0),
        efforts=np.arange(p, dtype=float),
        hold=seq == 99,
    )


def make_status(seq=0, m=8, p=6, tensions=True):
    return ArmStatus(
        utime=777 + seq,
        seq=seq,
        command_seq=seq - 1,
        lengths=np.linspace(0.5, 1.2, m),
        joint_positions=np.linspace(-1.0, 1.0, p),
        tensions=np.full(m, 18.5) if tensions else None,
        fault=4 if seq == 3 else 0,
    )


def poll(transport, count=1, timeout=30.0):
    """Receive until ``count`` messages arrived or ``timeout`` [s] passed (a generous bound: it
    only catches a message that never comes)."""
    out = []
    deadline = time.monotonic() + timeout
    while len(out) < count and time.monotonic() < deadline:
        out += transport.receive()
        if len(out) < count:
            time.sleep(0.001)
    return out


def test_transport_is_abstract_and_roles_are_checked():
    with pytest.raises(TypeError):
        Transport("controller")
    with pytest.raises(ValueError, match="role"):
        LcmTransport(DrakeLcm("memq://"), "robot")
    with pytest.raises(ValueError, match="lcm"):
        LcmTransport("", "arm")  # an empty URL would mean LCM's default (network)


# ------------------------------------------------------------------------------------------ LCM


def test_lcm_transport_exchange_on_shared_memq_instance():
    lcm = DrakeLcm("memq://")
    ctrl = LcmTransport(lcm, "controller")
    arm = LcmTransport(lcm, "arm")
    assert ctrl.send_channel == "DRAKE_CABLE_COMMAND" and ctrl.receive_channel == "DRAKE_CABLE_STATUS"
    assert arm.send_channel == "DRAKE_CABLE_STATUS" and ctrl.url == "memq://"

    cmds = [make_command(0), make_command(1, p=0), make_command(99)]
    for c in cmds:
        ctrl.send(c)
    assert ctrl.receive() == []  # the controller does not hear its own commands (it may dispatch them)
    assert arm.receive() == cmds
    assert arm.receive() == []

    statuses = [make_status(0), make_status(1, tensions=False), make_status(3)]
    for s in statuses:
        arm.send(s)
    got = ctrl.receive()
    assert got == statuses
    assert got[1].tensions is None and got[2].fault == 4
    np.testing.assert_array_equal(got[0].lengths, statuses[0].lengths)  # float64 over LCM: exact
    assert ctrl.frames_rejected == 0 and arm.frames_rejected == 0

    with pytest.raises(TypeError, match="msg"):
        ctrl.send(make_status())
    with pytest.raises(TypeError, match="msg"):
        arm.send(make_command())
    ctrl.close()
    arm.send(make_status(5))
    assert ctrl.receive() == []
    with pytest.raises(RuntimeError):
        ctrl.send(make_command())


def test_separate_memq_instances_do_not_communicate():
    # memq:// is a per-DrakeLcm-instance queue: the same URL is not enough, the object must be shared.
    ctrl = LcmTransport("memq://", "controller")
    arm = LcmTransport("memq://", "arm")
    ctrl.send(make_command())
    assert arm.receive() == [] and ctrl.receive() == []
    # The owned instance does deliver to itself (it is a working LCM).
    ctrl.lcm.Publish("DRAKE_CABLE_STATUS", status_to_lcm(make_status()).encode())
    assert ctrl.receive() == [make_status()]


def test_lcm_transport_custom_channels_and_rejections():
    lcm = DrakeLcm("memq://")
    ctrl = LcmTransport(lcm, "controller", command_channel="ARM1_CMD", status_channel="ARM1_STATUS")
    arm = LcmTransport(lcm, "arm", command_channel="ARM1_CMD", status_channel="ARM1_STATUS")
    other = LcmTransport(lcm, "arm")  # default channels: hears nothing of ARM1
    lcm.Publish("ARM1_STATUS", b"\x00" * 20)  # not an arm_status_t fingerprint
    lcm.Publish("ARM1_STATUS", cable_command_t().encode())  # another LCM type on the channel
    good = status_to_lcm(make_status()).encode()
    lcm.Publish("ARM1_STATUS", good[:-6])  # truncated
    bad = status_to_lcm(make_status(tensions=False))
    bad.has_tensions = True  # inconsistent with num_tensions = 0
    lcm.Publish("ARM1_STATUS", bad.encode())
    lcm.Publish("ARM1_STATUS", good)
    assert ctrl.receive() == [make_status()]
    assert ctrl.rejected["type"] == 2 and ctrl.rejected["payload"] == 2
    assert ctrl.frames_rejected == 4
    ctrl.send(make_command(4))
    assert arm.receive() == [make_command(4)]
    assert other.receive() == []


# --------------------------------------------------------------------------------------- serial


@pytest.fixture
def pty_link():
    """(controller transport on the pty slave via pyserial, arm transport on the master fd)."""
    master, path = open_pty_pair()
    ctrl = open_serial_transport(path, "controller")
    arm = SerialTransport(FdPort(master), "arm")
    yield ctrl, arm
    ctrl.close()
    arm.close()


def test_serial_transport_exchange_over_pty(pty_link):
    ctrl, arm = pty_link
    assert isinstance(ctrl.port, serial.Serial) and ctrl.port.timeout == 0
    assert arm.receive() == [] and ctrl.receive() == []

    cmds = [make_command(0), make_command(1, p=0), make_command(99)]
    for c in cmds:
        ctrl.send(c)
    got = poll(arm, len(cmds))
    assert got == cmds and got[2].hold

    statuses = [make_status(0), make_status(1, tensions=False), make_status(3, p=0)]
    for s in statuses:
        arm.send(s)
    got = poll(ctrl, len(statuses))
    assert got == statuses and got[1].tensions is None
    assert ctrl.frames_rejected == 0 and arm.frames_rejected == 0


def test_serial_corrupted_frame_rejected_by_receiver(pty_link):
    ctrl, arm = pty_link
    bad = bytearray(encode_frame(make_command(1)))
    bad[6 + 40] ^= 0x04  # a bit of the payload flipped on the wire
    ctrl.port.write(bytes(bad) + b"\x00\x13garbage" + encode_frame(make_command(2)))
    assert poll(arm, 1) == [make_command(2)]
    assert arm.rejected["crc"] == 1 and arm.frames_rejected == 1

    # A well-formed frame of the wrong direction (a status sent to the arm) is counted under "type".
    ctrl.port.write(encode_frame(make_status(0)) + encode_frame(make_command(3)))
    assert poll(arm, 1) == [make_command(3)]
    assert arm.rejected["type"] == 1 and arm.frames_rejected == 2

    # And the other direction: a truncated-then-resent status reaches the controller once.
    frame = encode_frame(make_status(7))
    arm.port.write(frame[:-5] + frame)
    assert poll(ctrl, 1) == [make_status(7)]
    assert ctrl.rejected["crc"] == 1 and ctrl.frames_rejected == 1


def test_serial_transport_on_loop_url_counts_its_own_echo_as_wrong_type():
    port = serial.serial_for_url("loop://", timeout=0)
    ctrl = SerialTransport(port, "controller")
    ctrl.send(make_command())
    assert ctrl.receive() == []
    assert ctrl.rejected["type"] == 1 and ctrl.frames_rejected == 1
    with pytest.raises(TypeError, match="msg"):
        ctrl.send(make_status())
    ctrl.close()
    assert not port.is_open
    assert ctrl.receive() == []


def test_fd_port_on_pty_master_before_the_slave_is_opened():
    master, path = open_pty_pair()
    port = FdPort(master)
    try:
        assert os.path.exists(path)
        assert port.in_waiting == 0
        assert port.read(100) == b""  # EIO (no slave open yet) reads as "nothing"
        with serial.Serial(path, 1_000_000, timeout=0) as s:
            s.write(struct.pack("<4B", 0xA5, 0x5A, 0x0A, 0x0D))  # raw: no CR/LF translation, no echo
            deadline = time.monotonic() + 30.0
            data = b""
            while len(data) < 4 and time.monotonic() < deadline:
                data += port.read(16)
            assert data == b"\xa5\x5a\x0a\x0d"
            time.sleep(0.01)
            assert s.in_waiting == 0  # nothing echoed back
    finally:
        port.close()
    with pytest.raises(OSError):
        port.read(1)
