"""CRTP codec, TOCs, log blocks and the protocol dispatcher, in-process."""

from __future__ import annotations

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fogpilot.sim.crtp import MalformedPacket, Packet, Port, build, parse
from fogpilot.sim.logblocks import E2BIG, EEXIST, ENOENT
from fogpilot.sim.protocol import CrtpProtocol
from fogpilot.sim.toc import CTYPES, decode, encode
from fogpilot.sim.vehicle import VirtualCrazyflie


@given(st.integers(0, 15), st.integers(0, 3), st.binary(max_size=30))
def test_packet_round_trip(port: int, channel: int, data: bytes) -> None:
    datagram = build(port, channel, data)
    assert datagram[0] & 0x0C == 0x0C  # link bits set, as the firmware does
    assert parse(datagram) == Packet(port, channel, data)


@pytest.mark.parametrize("size", [0, 32, 100])
def test_parse_rejects_bad_sizes(size: int) -> None:
    with pytest.raises(MalformedPacket):
        parse(bytes(size))


@given(st.sampled_from(sorted(CTYPES)), st.floats(allow_nan=False, width=32))
def test_value_codec_saturates_and_round_trips(name: str, value: float) -> None:
    ctype = CTYPES[name]
    out = decode(ctype, encode(ctype, value))
    assert ctype.lo <= out <= ctype.hi
    if not ctype.integer and abs(value) < 60000:
        assert out == pytest.approx(value, rel=1e-3, abs=0.1)


def protocol() -> CrtpProtocol:
    return CrtpProtocol(VirtualCrazyflie(seed=0))


def ask(proto: CrtpProtocol, port: int, channel: int, data: bytes) -> list[Packet]:
    return proto.handle(Packet(port, channel, data))


def test_connect_sequence_shapes() -> None:
    proto = protocol()
    (src,) = ask(proto, Port.LINKCTRL, 1, b"\0")
    assert src.data.startswith(b"Bitcraze Crazyflie") and len(src.data) == 30
    (ver,) = ask(proto, Port.PLATFORM, 1, b"\0")
    assert ver.data[0] == 0 and struct.unpack("<i", ver.data[1:5])[0] == 12
    (info,) = ask(proto, Port.LOGGING, 0, b"\x03")
    count, crc = struct.unpack("<HI", info.data[1:7])
    assert count == len(proto.log_toc) and crc == proto.log_toc.crc and info.data[7:] == b"\x10\x80"
    (item,) = ask(proto, Port.LOGGING, 0, b"\x02\x00\x00")
    assert item.data[:4] == b"\x02\x00\x00\x07" and item.data[4:] == b"stabilizer\0roll\0"
    (mem,) = ask(proto, Port.MEM, 0, b"\x01")
    assert mem.data == b"\x01\x00"
    index = proto.param_toc.ids["pid_rate.roll_kp"]
    (value,) = ask(proto, Port.PARAM, 1, struct.pack("<H", index))
    assert value.data[2] == 0 and struct.unpack("<f", value.data[3:])[0] == 250.0


def test_param_write_changes_the_model_and_is_echoed() -> None:
    proto = protocol()
    index = proto.param_toc.ids["pid_attitude.roll_kp"]
    (echo,) = ask(proto, Port.PARAM, 2, struct.pack("<Hf", index, 4.5))
    assert struct.unpack("<Hf", echo.data) == (index, 4.5)
    assert proto.vehicle.firmware.attitude.att_roll.kp == 4.5
    ro = proto.param_toc.ids["deck.bcFlow2"]
    (echo,) = ask(proto, Port.PARAM, 2, struct.pack("<HB", ro, 0))
    assert echo.data[2] == 1  # read-only: the echo carries the unchanged value


def test_log_blocks_lifecycle_and_errors() -> None:
    proto = protocol()
    roll, vbat = proto.log_toc.ids["stabilizer.roll"], proto.log_toc.ids["pm.vbat"]
    create = bytes((6, 1, 7)) + struct.pack("<H", roll) + bytes((7,)) + struct.pack("<H", vbat)
    assert ask(proto, Port.LOGGING, 1, create)[0].data == bytes((6, 1, 0))
    assert ask(proto, Port.LOGGING, 1, create)[0].data == bytes((6, 1, EEXIST))
    too_big = bytes((6, 2)) + (bytes((7,)) + struct.pack("<H", roll)) * 7
    assert ask(proto, Port.LOGGING, 1, too_big)[0].data == bytes((6, 2, E2BIG))
    unknown = bytes((6, 3, 7)) + struct.pack("<H", 9999)
    assert ask(proto, Port.LOGGING, 1, unknown)[0].data == bytes((6, 3, ENOENT))
    assert ask(proto, Port.LOGGING, 1, bytes((3, 1, 1)))[0].data == bytes((3, 1, 0))
    proto.vehicle.advance(0.05)
    data = proto.due_log_data()
    assert len(data) == 1 and data[0].data[0] == 1 and len(data[0].data) == 4 + 8
    assert struct.unpack("<f", data[0].data[8:12])[0] == pytest.approx(4.15, abs=0.2)
    proto.new_client()
    proto.vehicle.advance(0.1)
    assert proto.due_log_data() == []
    assert ask(proto, Port.LOGGING, 1, bytes((2, 1)))[0].data == bytes((2, 1, ENOENT))


def test_setpoints_reach_the_firmware() -> None:
    proto = protocol()
    assert ask(proto, Port.COMMANDER, 0, struct.pack("<fffH", 3.0, -2.0, 10.0, 0)) == []
    sp = proto.vehicle.firmware.commander.setpoint
    assert (sp.roll, sp.pitch, sp.yaw_rate) == (3.0, -2.0, -10.0)
    ask(proto, Port.COMMANDER_GENERIC, 0, struct.pack("<Bffff", 10, 0.1, 0.0, 5.0, 0.4))
    sp = proto.vehicle.firmware.commander.setpoint
    assert sp.mode.value == "hover" and sp.z == pytest.approx(0.4) and sp.yaw_rate == 5.0
    with pytest.raises(MalformedPacket):
        ask(proto, Port.COMMANDER, 0, struct.pack("<fffH", float("nan"), 0, 0, 0))
    with pytest.raises(MalformedPacket):
        ask(proto, Port.COMMANDER, 0, b"\x00\x01")


_FUZZ = protocol()  # one instance on purpose: state left by one packet meets the next


@settings(max_examples=400, deadline=None)
@given(st.integers(0, 15), st.integers(0, 3), st.binary(max_size=30))
def test_any_packet_is_answered_or_rejected_never_crashes(
    port: int, channel: int, data: bytes
) -> None:
    proto = _FUZZ
    try:
        replies = proto.handle(Packet(port, channel, data))
    except MalformedPacket:
        return
    for reply in replies:
        assert len(reply.to_bytes()) <= 31
    proto.vehicle.step(0.002)  # whatever it set, the model keeps running
