"""The codec and decode(), the trust boundary: round trips and every kind of bad input."""

from __future__ import annotations

import math
import time
from typing import Any

import msgpack
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fogpilot.schemas import (
    MESSAGE_TYPES,
    Control,
    DecodeError,
    Frame,
    GestureCommand,
    Message,
    Setpoint,
    Telemetry,
    decode,
    decode_any,
    encode,
    encoding_for,
)
from fogpilot.schemas.codec import MAX_MESSAGE_PAYLOAD
from fogtest.strategies import any_message

NOW = time.time_ns()


def packed(fields: dict[str, Any]) -> bytes:
    data: bytes = msgpack.packb(fields, use_bin_type=True)
    return data


def setpoint_fields(**overrides: Any) -> dict[str, Any]:
    fields: dict[str, Any] = {
        "v": 1,
        "uav": "cf1",
        "seq": 3,
        "stamp_ns": NOW,
        "roll": 1.5,
        "pitch": -2.0,
        "yawrate": 10.0,
        "thrust": 38000,
    }
    fields.update(overrides)
    return fields


@settings(max_examples=300, suppress_health_check=[HealthCheck.too_slow])
@given(any_message())
def test_every_message_round_trips(message: Message) -> None:
    assert decode(encode(message), type(message)) == message


@settings(max_examples=500)
@given(st.binary(max_size=512))
def test_arbitrary_bytes_raise_only_decode_error(payload: bytes) -> None:
    for schema in MESSAGE_TYPES.values():
        try:
            decode(payload, schema)
        except DecodeError:
            pass


scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**63), 2**64 - 1),
    st.floats(),
    st.text(max_size=8),
    st.binary(max_size=8),
)


@settings(max_examples=500)
@given(
    st.dictionaries(
        st.sampled_from(
            [
                "v",
                "uav",
                "cam",
                "seq",
                "stamp_ns",
                "roll",
                "pitch",
                "yaw",
                "yawrate",
                "thrust",
                "gesture",
                "action",
                "data",
                "width",
                "height",
                "encoding",
            ]
        ),
        st.one_of(
            scalars,
            st.lists(scalars, max_size=3),
            st.dictionaries(st.text(max_size=3), scalars, max_size=2),
        ),
    )
)
def test_arbitrary_maps_raise_only_decode_error(fields: dict[str, Any]) -> None:
    payload = packed(fields)
    for schema in MESSAGE_TYPES.values():
        try:
            message = decode(payload, schema)
        except DecodeError:
            continue
        assert isinstance(message, schema)  # whatever passes is a valid instance


def test_contract_fields_alone_are_accepted() -> None:
    """Outside tools build messages by hand with only the fields DESIGN names."""
    assert decode(packed(setpoint_fields()), Setpoint).thrust == 38000
    telemetry = {
        "v": 1,
        "uav": "cf1",
        "seq": 1,
        "stamp_ns": NOW,
        "roll": 0.1,
        "pitch": 0.2,
        "yaw": -179.0,
        "thrust": 36000.0,
    }
    assert decode(packed(telemetry), Telemetry).z is None
    gesture = {"v": 1, "uav": "cf1", "cam": "cam0", "seq": 0, "stamp_ns": NOW, "gesture": "up"}
    assert decode(packed(gesture), GestureCommand).gesture == "up"
    for action in ("arm", "takeoff", "land", "stop", "disarm"):
        control = {"v": 1, "uav": "cf1", "seq": 0, "stamp_ns": NOW, "action": action}
        assert decode(packed(control), Control).action == action
    frame = {
        "v": 1,
        "cam": "cam0",
        "seq": 0,
        "stamp_ns": NOW,
        "width": 2,
        "height": 1,
        "encoding": "bgr8",
        "data": bytes(6),
    }
    assert decode(packed(frame), Frame).width == 2


def test_integer_values_for_float_fields_are_accepted() -> None:
    assert decode(packed(setpoint_fields(roll=2, yawrate=0)), Setpoint).roll == 2.0


@pytest.mark.parametrize(
    "overrides, reason",
    [
        ({"roll": math.nan}, "roll"),
        ({"pitch": math.inf}, "pitch"),
        ({"yawrate": -math.inf}, "yawrate"),
        ({"roll": "1.0"}, "roll"),
        ({"thrust": True}, "thrust"),
        ({"thrust": 70000}, "thrust"),
        ({"thrust": -1}, "thrust"),
        ({"thrust": 1.5}, "thrust"),
        ({"roll": 91.0}, "roll"),
        ({"uav": "cf/1"}, "uav"),
        ({"uav": "*"}, "uav"),
        ({"seq": -1}, "seq"),
        ({"extra": 1}, "extra"),
        ({"v": 2}, "version"),
        ({"v": "1"}, "version"),
        ({"v": True}, "version"),
    ],
)
def test_bad_setpoints_are_rejected(overrides: dict[str, Any], reason: str) -> None:
    with pytest.raises(DecodeError) as info:
        decode(packed(setpoint_fields(**overrides)), Setpoint)
    assert reason in str(info.value)


@pytest.mark.parametrize(
    "missing", ["uav", "seq", "stamp_ns", "roll", "pitch", "yawrate", "thrust", "v"]
)
def test_missing_fields_are_rejected(missing: str) -> None:
    fields = setpoint_fields()
    del fields[missing]
    with pytest.raises(DecodeError):
        decode(packed(fields), Setpoint)


def test_oversized_and_non_map_payloads_are_rejected() -> None:
    with pytest.raises(DecodeError, match="exceeds"):
        decode(packed(setpoint_fields(pad=b"x" * MAX_MESSAGE_PAYLOAD)), Setpoint)
    with pytest.raises(DecodeError, match="not a map"):
        decode(packed([1, 2, 3]), Setpoint)  # type: ignore[arg-type]
    with pytest.raises(DecodeError, match="not msgpack"):
        decode(b"\xc1", Setpoint)
    with pytest.raises(DecodeError):
        decode(b"", Setpoint)


def test_frame_data_must_match_its_header() -> None:
    fields = {
        "v": 1,
        "cam": "cam0",
        "seq": 0,
        "stamp_ns": NOW,
        "width": 4,
        "height": 4,
        "encoding": "bgr8",
        "data": bytes(10),
    }
    with pytest.raises(DecodeError, match="width"):
        decode(packed(fields), Frame)
    fields.update(encoding="jpeg", data=b"not a jpeg")
    with pytest.raises(DecodeError, match="SOI"):
        decode(packed(fields), Frame)


def test_hover_setpoint_needs_height() -> None:
    with pytest.raises(DecodeError, match="z"):
        decode(packed(setpoint_fields(kind="hover")), Setpoint)
    assert decode(packed(setpoint_fields(kind="hover", z=0.5)), Setpoint).z == 0.5


def test_wire_format_is_a_plain_msgpack_map_with_version() -> None:
    message = Setpoint(uav="cf1", seq=1, stamp_ns=NOW, roll=0.0, pitch=0.0, yawrate=0.0, thrust=0)
    fields = msgpack.unpackb(encode(message), raw=False)
    assert fields["v"] == 1 and fields["uav"] == "cf1" and fields["thrust"] == 0
    assert encoding_for(Setpoint) == "application/msgpack;fogpilot.Setpoint"
    assert decode_any(encode(message), "fogpilot.Setpoint") == message
    with pytest.raises(DecodeError, match="unknown schema"):
        decode_any(encode(message), "Nope")
