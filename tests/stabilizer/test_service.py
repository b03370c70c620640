"""Router + ``fogpilot stabilizer`` as real processes, driven over Zenoh by the test."""

from __future__ import annotations

import queue
import time

import pytest

from fogpilot.schemas import (
    Control,
    GestureCommand,
    Setpoint,
    StabilizerState,
    Telemetry,
    decode,
    encode,
)
from fogpilot.schemas.keys import Keys
from fogtest.clients import matched_publisher, wait_for_stats

pytestmark = pytest.mark.slow
KEYS = Keys()


def _telemetry(seq: int) -> bytes:
    return encode(
        Telemetry(
            uav="cf1",
            seq=seq,
            stamp_ns=time.time_ns(),
            roll=0.0,
            pitch=0.0,
            yaw=179.5,
            thrust=0.0,
            z=0.0,
            vz=0.0,
            drone_ms=seq * 10,
        )
    )


def test_setpoints_at_50hz_takeoff_and_garbage_counted(harness) -> None:  # type: ignore[no-untyped-def]
    harness.start("stab", "stabilizer", "--uav", "cf1", service="stabilizer")
    setpoints: queue.Queue[tuple[float, Setpoint]] = queue.Queue()
    states: queue.Queue[StabilizerState] = queue.Queue()
    session = harness.session
    session.declare_subscriber(
        KEYS.setpoint("cf1"),
        lambda s: setpoints.put((time.monotonic(), decode(s.payload.to_bytes(), Setpoint))),
    )
    session.declare_subscriber(
        KEYS.state("cf1"), lambda s: states.put(decode(s.payload.to_bytes(), StabilizerState))
    )
    telemetry = matched_publisher(session, KEYS.telemetry("cf1"))
    control = matched_publisher(session, KEYS.control("cf1"))
    # Before any telemetry: idle, stop setpoints at ~50 Hz.
    first = [setpoints.get(timeout=5.0) for _ in range(26)]
    period = (first[-1][0] - first[0][0]) / 25
    assert 0.015 < period < 0.03
    assert all(sp.kind == "stop" for _, sp in first)
    telemetry.put(_telemetry(1))
    control.put(encode(Control(uav="cf1", seq=1, stamp_ns=1, action="arm")))
    control.put(encode(Control(uav="cf1", seq=2, stamp_ns=1, action="takeoff")))
    garbage = [
        b"\x00\x01",
        b"not msgpack",
        encode(Control(uav="cf2", seq=3, stamp_ns=1, action="stop")),
    ]
    for payload in garbage:
        telemetry.put(payload)
    thrust_seen, zero_first, seq = False, False, 1
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and not thrust_seen:
        seq += 1
        telemetry.put(_telemetry(seq))
        try:
            _, sp = setpoints.get(timeout=0.05)
        except queue.Empty:
            continue
        zero_first = zero_first or (sp.kind == "attitude" and sp.thrust == 0)
        thrust_seen = sp.thrust > 0
    assert zero_first and thrust_seen  # thrust-lock handshake, then thrust
    state = states.get(timeout=5.0)
    while state.flight not in ("takeoff", "flying"):
        state = states.get(timeout=5.0)
    assert state.correction == "trim" and -180.0 <= state.yaw <= 180.0
    stats = wait_for_stats(
        session, "stabilizer", "stab", lambda s: s.rejected.get("telemetry", 0) >= len(garbage)
    )
    assert stats.rejected["telemetry"] >= len(garbage)
    assert harness.group.processes["stab"].alive()


def _hover_telemetry(seq: int) -> bytes:
    return encode(
        Telemetry(
            uav="cf1",
            seq=seq,
            stamp_ns=time.time_ns(),
            roll=0.0,
            pitch=0.0,
            yaw=10.0,
            thrust=40000.0,
            z=0.5,
            vz=0.0,
            drone_ms=seq * 10,
        )
    )


def test_gesture_publishes_at_once_with_its_origin_stamp(harness) -> None:  # type: ignore[no-untyped-def]
    """A new gesture that moves a target gets its own setpoint at once, and the gesture's
    origin stamp rides on it (and on the next scheduled one) for e2e latency tracing."""
    harness.start("stab", "stabilizer", "--uav", "cf1", service="stabilizer")
    session = harness.session
    token = session.liveliness().declare_token(KEYS.alive("gesture", "test"))
    setpoints: queue.Queue[Setpoint] = queue.Queue()
    states: queue.Queue[StabilizerState] = queue.Queue()
    session.declare_subscriber(
        KEYS.setpoint("cf1"), lambda s: setpoints.put(decode(s.payload.to_bytes(), Setpoint))
    )
    session.declare_subscriber(
        KEYS.state("cf1"), lambda s: states.put(decode(s.payload.to_bytes(), StabilizerState))
    )
    telemetry = matched_publisher(session, KEYS.telemetry("cf1"))
    control = matched_publisher(session, KEYS.control("cf1"))
    gestures = matched_publisher(session, KEYS.gesture("cf1"))
    telemetry.put(_hover_telemetry(1))
    control.put(encode(Control(uav="cf1", seq=1, stamp_ns=1, action="arm")))
    control.put(encode(Control(uav="cf1", seq=2, stamp_ns=1, action="takeoff")))
    seq, flight = 1, ""
    deadline = time.monotonic() + 15.0
    while flight != "flying" and time.monotonic() < deadline:
        seq += 1
        telemetry.put(_hover_telemetry(seq))  # "already at 0.5 m": take-off completes
        try:
            flight = states.get(timeout=0.02).flight
        except queue.Empty:
            continue
    assert flight == "flying"
    origin = time.time_ns() - 40_000_000
    command = GestureCommand(
        uav="cf1",
        cam="cam0",
        seq=1,
        stamp_ns=time.time_ns(),
        gesture="left",
        origin_stamp_ns=origin,
    )
    gestures.put(encode(command))
    carrying: list[Setpoint] = []
    deadline = time.monotonic() + 5.0
    while len(carrying) < 2 and time.monotonic() < deadline:
        sp = setpoints.get(timeout=1.0)
        if sp.origin_stamp_ns == origin:
            carrying.append(sp)
        else:
            assert not carrying, "the origin rides on two consecutive setpoints only"
    assert len(carrying) == 2 and carrying[1].seq == carrying[0].seq + 1
    assert carrying[0].yawrate < 0.0  # counter-clockwise turn requested (cflib sign)
    # Two in a row is the proof of the extra setpoint: a scheduled tick clears the origin.
    token.undeclare()
