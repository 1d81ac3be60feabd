"""Hardware messages: validation, serial payload and LCM round trips, version-1 framing and its decoder."""

import struct

import numpy as np
import pytest

from drake_cable.hardware import (
    ArmStatus,
    CableCommand,
    FrameDecoder,
    command_from_lcm,
    command_to_lcm,
    crc16_ccitt_false,
    encode_frame,
    status_from_lcm,
    status_to_lcm,
)
from drake_cable.hardware.lcmtypes import arm_status_t, cable_command_t


def make_command(m=8, p=6, seq=7, hold=False):
    rng = np.random.default_rng(seq)
    return CableCommand(
        utime=1_234_567_890_123,
        seq=seq,
        lengths=rng.uniform(0.2, 1.5, m),
        tensions=rng.uniform(5.0, 80.0, m),
        efforts=rng.normal(0.0, 3.0, p),
        hold=hold,
    )


def make_status(m=8, p=6, tensions=True, seq=11, fault=0):
    rng = np.random.default_rng(100 + seq)
    return ArmStatus(
        utime=-42,  # arm clock, any int64
        seq=seq,
        command_seq=seq - 1,
        lengths=rng.uniform(0.2, 1.5, m),
        joint_positions=rng.normal(0.0, 1.0, p),
        tensions=rng.uniform(5.0, 80.0, m) if tensions else None,
        fault=fault,
    )


def frame_with(version=1, mtype=1, payload=b"", length=None):
    """A frame built by hand (valid CRC) to exercise the decoder's checks."""
    length = len(payload) if length is None else length
    body = struct.pack("<BBH", version, mtype, length) + payload
    return b"\xa5\x5a" + body + struct.pack("<H", crc16_ccitt_false(body))


def crc_bitwise(data: bytes) -> int:
    """Reference CRC-16/CCITT-FALSE, bit by bit as in docs/hardware_protocol.md."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


# ------------------------------------------------------------------------------------------- CRC


def test_crc_test_vector():
    assert crc16_ccitt_false(b"123456789") == 0x29B1
    assert crc_bitwise(b"123456789") == 0x29B1
    rng = np.random.default_rng(0)
    for n in (0, 1, 2, 31, 257):
        data = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
        assert crc16_ccitt_false(data) == crc_bitwise(data)


# ------------------------------------------------------------------------------ serial payloads


@pytest.mark.parametrize("m,p", [(8, 6), (8, 0), (1, 0)])
@pytest.mark.parametrize("hold", [False, True])
def test_command_payload_round_trip(m, p, hold):
    cmd = make_command(m, p, hold=hold)
    payload = cmd.encode()
    assert len(payload) == 24 + 4 * (2 * m + p)
    # Byte layout of docs/hardware_protocol.md.
    assert struct.unpack_from("<qqHHI", payload) == (cmd.utime, cmd.seq, m, p, int(hold))
    lengths = np.frombuffer(payload, "<f4", m, 24)
    tensions = np.frombuffer(payload, "<f4", m, 24 + 4 * m)
    efforts = np.frombuffer(payload, "<f4", p, 24 + 8 * m)
    np.testing.assert_array_equal(lengths, cmd.lengths.astype(np.float32))
    np.testing.assert_array_equal(tensions, cmd.tensions.astype(np.float32))
    np.testing.assert_array_equal(efforts, cmd.efforts.astype(np.float32))

    back = CableCommand.decode(payload)
    assert back == cmd
    assert back.hold is hold and back.efforts.shape == (p,)
    np.testing.assert_allclose(back.lengths, cmd.lengths, rtol=1e-7)
    assert back.encode() == payload


@pytest.mark.parametrize("m,p", [(8, 6), (8, 0)])
@pytest.mark.parametrize("tensions", [True, False])
def test_status_payload_round_trip(m, p, tensions):
    st = make_status(m, p, tensions=tensions, fault=5)
    payload = st.encode()
    t = m if tensions else 0
    assert len(payload) == 36 + 4 * (m + p + t)
    assert struct.unpack_from("<qqqHHII", payload) == (
        st.utime,
        st.seq,
        st.command_seq,
        m,
        p,
        5,
        int(tensions),
    )
    np.testing.assert_array_equal(np.frombuffer(payload, "<f4", m, 36), st.lengths.astype(np.float32))
    np.testing.assert_array_equal(
        np.frombuffer(payload, "<f4", p, 36 + 4 * m), st.joint_positions.astype(np.float32)
    )
    back = ArmStatus.decode(payload)
    assert back == st
    assert (back.tensions is None) == (not tensions)
    assert back.joint_positions.shape == (p,)


def test_status_nan_tension_round_trips_and_compares_equal():
    st = make_status()
    st.tensions[3] = np.nan
    back = ArmStatus.decode(st.encode())
    assert np.isnan(back.tensions[3])
    assert back == st


def test_equality_detects_differences():
    cmd = make_command()
    other = make_command()
    assert cmd == other
    other.lengths[0] += 1e-3
    assert cmd != other
    assert make_command(hold=True) != cmd
    st = make_status(tensions=True)
    assert st != make_status(tensions=False)
    assert st != make_status(fault=1)
    assert cmd != st


def test_validation_names_the_field():
    with pytest.raises(ValueError, match="^tensions"):
        CableCommand(0, 0, np.ones(8), np.ones(7), np.zeros(6))
    with pytest.raises(ValueError, match="^lengths.*NaN"):
        CableCommand(0, 0, [1.0, np.nan], [1.0, 1.0], [])
    with pytest.raises(ValueError, match="^efforts.*inf"):
        CableCommand(0, 0, [1.0], [1.0], [np.inf])
    with pytest.raises(ValueError, match="^lengths.*1-D"):
        CableCommand(0, 0, np.ones((2, 2)), np.ones(4), [])
    with pytest.raises(ValueError, match="^lengths.*at least one"):
        CableCommand(0, 0, [], [], [])
    with pytest.raises(ValueError, match="^seq"):
        CableCommand(0, -1, [1.0], [1.0], [])
    with pytest.raises(ValueError, match="^hold"):
        CableCommand(0, 0, [1.0], [1.0], [], hold="yes")
    with pytest.raises(ValueError, match="^tensions"):
        ArmStatus(0, 0, -1, np.ones(8), np.zeros(6), np.ones(6))
    with pytest.raises(ValueError, match="^joint_positions.*NaN"):
        ArmStatus(0, 0, -1, np.ones(2), [np.nan], None)
    with pytest.raises(ValueError, match="^command_seq"):
        ArmStatus(0, 0, -2, np.ones(2), [], None)
    with pytest.raises(ValueError, match="^fault"):
        ArmStatus(0, 0, -1, np.ones(2), [], None, fault=-1)
    with pytest.raises(ValueError, match="^utime"):
        ArmStatus(2.5, 0, -1, np.ones(2), [], None)
    # Accepted: p = 0, no tensions, NaN in a load cell, a copy of the caller's array.
    lengths = np.ones(3)
    st = ArmStatus(0, 0, -1, lengths, [], [1.0, np.nan, 2.0])
    lengths[0] = 5.0
    assert st.lengths[0] == 1.0


def test_decode_rejects_malformed_payloads():
    payload = make_command().encode()
    with pytest.raises(ValueError, match="payload"):
        CableCommand.decode(payload[:-1])
    with pytest.raises(ValueError, match="payload"):
        CableCommand.decode(payload[:10])
    bad_flags = bytearray(payload)
    bad_flags[20] |= 0x02
    with pytest.raises(ValueError, match="flags"):
        CableCommand.decode(bytes(bad_flags))
    nan = bytearray(payload)
    nan[24:28] = struct.pack("<f", float("nan"))
    with pytest.raises(ValueError, match="lengths"):
        CableCommand.decode(bytes(nan))
    with pytest.raises(ValueError, match="payload"):
        ArmStatus.decode(make_status(tensions=True).encode()[:-4])


# ------------------------------------------------------------------------------------------ LCM


@pytest.mark.parametrize("m,p", [(8, 6), (8, 0)])
def test_command_lcm_round_trip(m, p):
    cmd = make_command(m, p, hold=True)
    msg = cable_command_t.decode(command_to_lcm(cmd).encode())
    assert (msg.num_cables, msg.num_efforts, msg.hold) == (m, p, True)
    back = command_from_lcm(msg)
    assert back == cmd
    # LCM carries float64: exact, not only after the float32 round trip.
    np.testing.assert_array_equal(back.lengths, cmd.lengths)
    np.testing.assert_array_equal(back.tensions, cmd.tensions)
    np.testing.assert_array_equal(back.efforts, cmd.efforts)


@pytest.mark.parametrize("m,p", [(8, 6), (8, 0)])
@pytest.mark.parametrize("tensions", [True, False])
def test_status_lcm_round_trip(m, p, tensions):
    st = make_status(m, p, tensions=tensions, fault=2)
    msg = arm_status_t.decode(status_to_lcm(st).encode())
    assert msg.has_tensions == tensions and msg.num_tensions == (m if tensions else 0)
    back = status_from_lcm(msg)
    assert back == st
    np.testing.assert_array_equal(back.lengths, st.lengths)
    np.testing.assert_array_equal(back.joint_positions, st.joint_positions)
    if tensions:
        np.testing.assert_array_equal(back.tensions, st.tensions)
    else:
        assert back.tensions is None


def test_lcm_conversion_rejects_inconsistent_counts():
    msg = status_to_lcm(make_status(tensions=False))
    msg.has_tensions = True  # but num_tensions = 0
    with pytest.raises(ValueError, match="num_tensions"):
        status_from_lcm(msg)
    cmd = command_to_lcm(make_command())
    cmd.num_efforts = 2
    with pytest.raises(ValueError, match="num_efforts"):
        command_from_lcm(cmd)


# -------------------------------------------------------------------------------------- framing


def test_frame_layout():
    cmd = make_command()
    frame = encode_frame(cmd)
    payload = cmd.encode()
    assert frame[:2] == b"\xa5\x5a"
    assert frame[2] == 1 and frame[3] == 1
    assert struct.unpack_from("<H", frame, 4)[0] == len(payload)
    assert frame[6:-2] == payload
    assert struct.unpack_from("<H", frame, len(frame) - 2)[0] == crc16_ccitt_false(frame[2:-2])
    assert encode_frame(make_status())[3] == 2
    with pytest.raises(TypeError):
        encode_frame(b"not a message")
    with pytest.raises(ValueError, match="payload"):
        encode_frame(make_command(m=600, p=0))  # 24 + 4 * 1200 bytes > 4096


def test_decoder_round_trip_both_types():
    dec = FrameDecoder()
    msgs = [make_command(), make_status(tensions=True), make_status(p=0, tensions=False), make_command(p=0)]
    out = dec.feed(b"".join(encode_frame(m) for m in msgs))
    assert out == msgs
    assert [type(m) for m in out] == [CableCommand, ArmStatus, ArmStatus, CableCommand]
    assert dec.frames_rejected == 0 and dec.frames_decoded == 4 and dec.buffered == 0


def test_flipped_payload_bit_rejected_as_crc_and_next_frame_decodes():
    dec = FrameDecoder()
    bad = bytearray(encode_frame(make_command(seq=1)))
    bad[6 + 30] ^= 0x10  # one bit inside the payload
    good = make_command(seq=2)
    assert dec.feed(bytes(bad) + encode_frame(good)) == [good]
    assert dec.rejected["crc"] == 1
    assert dec.frames_rejected == 1
    # Flipped CRC byte: same verdict.
    bad = bytearray(encode_frame(good))
    bad[-1] ^= 0x01
    assert dec.feed(bytes(bad)) == []
    assert dec.rejected["crc"] == 2


def test_garbage_before_frame_is_skipped():
    dec = FrameDecoder()
    cmd = make_command()
    garbage = b"\x00\xff\xa5\x13hello\xa5"  # includes a lone first marker byte just before the frame
    assert dec.feed(garbage + encode_frame(cmd)) == [cmd]
    assert dec.frames_rejected == 0
    assert dec.bytes_skipped == len(garbage)


def test_frame_split_across_feeds():
    dec = FrameDecoder()
    st = make_status()
    frame = encode_frame(st)
    out = []
    for i in range(len(frame)):  # one byte at a time, including a split marker
        out += dec.feed(frame[i : i + 1])
        if i < len(frame) - 1:
            assert out == []
    assert out == [st]
    # Uneven chunks of two frames.
    cmd = make_command()
    stream = encode_frame(cmd) + frame
    chunks = [stream[:3], stream[3:50], stream[50:130], stream[130:]]
    out = [m for c in chunks for m in dec.feed(c)]
    assert out == [cmd, st]
    assert dec.frames_rejected == 0


def test_wrong_version_type_length_and_payload_rejected_and_counted():
    dec = FrameDecoder()
    good = make_command()
    payload = good.encode()
    cases = [
        (frame_with(version=2, mtype=1, payload=payload), "version"),
        (frame_with(version=0, mtype=1, payload=payload), "version"),
        (frame_with(mtype=9, payload=payload), "type"),
        (frame_with(mtype=0, payload=payload), "type"),
        (frame_with(mtype=1, length=4097), "length"),
        (frame_with(mtype=1, length=0xFFFF), "length"),
        (frame_with(mtype=1, payload=payload[:-4]), "payload"),  # counts do not match the length
        (frame_with(mtype=2, payload=payload), "payload"),  # a command payload typed as status
        (frame_with(mtype=1, payload=b""), "payload"),
    ]
    for i, (frame, reason) in enumerate(cases, start=1):
        assert dec.feed(frame + encode_frame(good)) == [good], reason
        assert dec.rejected[reason] >= 1, reason
        assert dec.frames_rejected == i, reason
    assert dec.rejected == {"crc": 0, "version": 2, "type": 2, "length": 2, "payload": 3}


def test_decoder_never_raises_and_recovers_every_frame_from_noise():
    rng = np.random.default_rng(1)
    dec = FrameDecoder()
    sent, stream = [], bytearray()
    for k in range(60):
        noise = rng.integers(0, 256, int(rng.integers(0, 200)), dtype=np.uint8).tobytes()
        if k % 7 == 0:
            noise += b"\xa5\x5a\x01"  # a truncated false header
        msg = make_command(seq=k) if k % 2 else make_status(seq=k, tensions=bool(k % 3))
        sent.append(msg)
        stream += noise + encode_frame(msg)
    stream += bytes(4200)  # flush a false header that claims a long payload
    out, pos = [], 0
    while pos < len(stream):
        n = int(rng.integers(1, 300))
        out += dec.feed(bytes(stream[pos : pos + n]))
        pos += n
    assert out == sent
    # Pure noise never raises and never yields a message.
    noise = rng.integers(0, 256, 50_000, dtype=np.uint8).tobytes()
    assert FrameDecoder().feed(noise) == []
    assert FrameDecoder().feed(b"\xa5\x5a" * 3000) == []


def test_protocol_doc_examples_match_the_encoder():
    from pathlib import Path

    doc = (Path(__file__).parents[1] / "docs" / "hardware_protocol.md").read_text()
    cmd = CableCommand(utime=1_000_000, seq=5, lengths=[1.0, 0.5], tensions=[20.0, 10.0], efforts=[])
    st = ArmStatus(
        utime=2000, seq=3, command_seq=5, lengths=[1.0, 0.5], joint_positions=[0.25], tensions=None
    )
    for msg, size in ((cmd, 48), (st, 56)):
        frame = encode_frame(msg)
        assert len(frame) == size
        assert f"`{frame.hex(' ')}`" in doc
        assert FrameDecoder().feed(frame) == [msg]
    assert "0x29B1" in doc
