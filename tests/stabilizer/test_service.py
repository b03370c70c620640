"""Router + ``fogpilot stabilizer`` as real processes, driven over Zenoh by the test."""

from __future__ import annotations

import contextlib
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


def _telemetry(seq: int, yaw: float = 179.5, thrust: float = 0.0, z: float = 0.0) -> bytes:
    """A level drone's telemetry (on the ground by default)."""
    return encode(
        Telemetry(
            uav="cf1",
            seq=seq,
            stamp_ns=time.time_ns(),
            roll=0.0,
            pitch=0.0,
            yaw=yaw,
            thrust=thrust,
            z=z,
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
    first = [setpoints.get(timeout=5.0) for _ in range(51)]
    # Paced, not free-running: on the stabilizer's own stamps, no tick runs before its
    # deadline, so 51 setpoints span at least 49 periods (the first may itself run up to
    # a period late). A loaded machine can only make them later, which sheds ticks (the
    # schedule and the shedding are unit-tested in tests/platform/test_pacing.py); this
    # check does not depend on the machine's speed.
    span_s = (first[-1][1].stamp_ns - first[0][1].stamp_ns) / 1e9
    assert span_s >= 49 * 0.02 - 0.002, span_s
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
        if seq % 25 == 0:  # a take-off that overtook the first telemetry was refused
            control.put(encode(Control(uav="cf1", seq=seq, stamp_ns=1, action="arm")))
            control.put(encode(Control(uav="cf1", seq=seq + 1, stamp_ns=1, action="takeoff")))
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
    return _telemetry(seq, yaw=10.0, thrust=40000.0, z=0.5)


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
    seq, flight = 1, ""
    deadline = time.monotonic() + 15.0
    while flight != "flying" and time.monotonic() < deadline:
        seq += 1
        telemetry.put(_hover_telemetry(seq))  # "already at 0.5 m": take-off completes
        if flight in ("", "idle", "armed") and seq % 25 == 2:
            # Different keys are not ordered: a take-off that overtook the first
            # telemetry is refused ("no altitude"), so ask again, as `fogpilot up` does.
            control.put(encode(Control(uav="cf1", seq=seq, stamp_ns=1, action="arm")))
            control.put(encode(Control(uav="cf1", seq=seq + 1, stamp_ns=1, action="takeoff")))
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


def _fly_service(harness) -> tuple[object, queue.Queue[StabilizerState], object, object]:  # type: ignore[no-untyped-def]
    """Start the service, hover it on synthetic telemetry; returns the session, the state
    queue and the telemetry and gesture publishers."""
    harness.start("stab", "stabilizer", "--uav", "cf1", service="stabilizer")
    session = harness.session
    states: queue.Queue[StabilizerState] = queue.Queue()
    session.declare_subscriber(
        KEYS.state("cf1"), lambda s: states.put(decode(s.payload.to_bytes(), StabilizerState))
    )
    telemetry = matched_publisher(session, KEYS.telemetry("cf1"))
    control = matched_publisher(session, KEYS.control("cf1"))
    gestures = matched_publisher(session, KEYS.gesture("cf1"))
    seq, flight = 1, ""
    deadline = time.monotonic() + 15.0
    while flight != "flying" and time.monotonic() < deadline:
        seq += 1
        telemetry.put(_hover_telemetry(seq))
        if seq % 10 == 0:
            gestures.put(_beat(seq))
        if flight in ("", "idle", "armed") and seq % 25 == 2:  # see above: unordered keys
            control.put(encode(Control(uav="cf1", seq=seq, stamp_ns=1, action="arm")))
            control.put(encode(Control(uav="cf1", seq=seq + 1, stamp_ns=1, action="takeoff")))
        with contextlib.suppress(queue.Empty):
            flight = states.get(timeout=0.02).flight
    assert flight == "flying"
    return session, states, telemetry, gestures


def _pump(
    states: queue.Queue[StabilizerState],
    until: object,
    timeout: float,
    feed: object,
) -> StabilizerState:
    """Call ``feed()`` every ~20 ms until a state satisfies ``until`` (or fail)."""
    deadline = time.monotonic() + timeout
    last: StabilizerState | None = None
    while time.monotonic() < deadline:
        feed()  # type: ignore[operator]
        try:
            last = states.get(timeout=0.02)
        except queue.Empty:
            continue
        if until(last):  # type: ignore[operator]
            return last
    raise AssertionError(f"state not reached; last {last}")


def _beat(seq: int, gesture: str = "none") -> bytes:
    return encode(
        GestureCommand(
            uav="cf1", cam="cam0", seq=seq, stamp_ns=time.time_ns(), gesture=gesture,
            heartbeat=True,
        )
    )  # fmt: skip


def test_radio_fade_of_1_5_s_resumes_the_flight(harness) -> None:  # type: ignore[no-untyped-def]
    """Telemetry silent for 1.5 s: level and descend, then back to flying, not landing."""
    session, states, telemetry, gestures = _fly_service(harness)
    seq = [1]

    def feed(tel: bool = True) -> None:
        seq[0] += 1
        if tel:
            telemetry.put(_hover_telemetry(seq[0]))  # type: ignore[attr-defined]
        if seq[0] % 10 == 0:
            gestures.put(_beat(seq[0]))  # type: ignore[attr-defined]

    fade_end = time.monotonic() + 1.5
    blind = _pump(states, lambda s: "stale" in s.reason, 1.5, lambda: feed(tel=False))
    assert blind.flight == "landing"
    while time.monotonic() < fade_end:
        feed(tel=False)
        with contextlib.suppress(queue.Empty):
            states.get(timeout=0.02)
    back = _pump(states, lambda s: s.flight == "flying", 2.0, feed)
    assert back.reason == "telemetry back"


def test_gesture_service_gone_holds_then_lands(harness) -> None:  # type: ignore[no-untyped-def]
    """Liveliness token gone: hold at once, landing ~2 s later, no take-off on return."""
    session, states, telemetry, gestures = _fly_service(harness)
    token = session.liveliness().declare_token(KEYS.alive("gesture", "test"))  # type: ignore[attr-defined]
    seq = [1]

    def feed(beat: bool = True) -> None:
        seq[0] += 1
        telemetry.put(_hover_telemetry(seq[0]))  # type: ignore[attr-defined]
        if beat and seq[0] % 10 == 0:
            # the stream reports "up" (one altitude step, then heartbeats): the state
            # shows the gesture while it is live and "none" from the moment it is held
            gestures.put(_beat(seq[0], "up"))  # type: ignore[attr-defined]

    _pump(states, lambda s: s.gesture == "up", 5.0, feed)
    token.undeclare()
    gone = time.monotonic()
    held = _pump(states, lambda s: s.gesture != "up", 5.0, lambda: feed(beat=False))
    # held at once, judged on the service's own clock: the hold came from the token,
    # before the stream itself could go stale (gesture_stale_s = 1 s after the last beat)
    assert held.flight == "flying" and held.gesture == "none", held
    assert held.gesture_age_ms is not None and held.gesture_age_ms < 1000.0, held
    landing = _pump(states, lambda s: s.flight == "landing", 6.0, lambda: feed(beat=False))
    took = time.monotonic() - gone
    assert took > 1.8 and "gesture" in landing.reason, took  # never early
    # never late, judged on the service's own clock (a loaded machine delays the test's
    # reading, not the service's decision): the last heartbeat came <= 0.25 s before the
    # token went; the hold starts when the token goes, or at the latest when the stream
    # goes stale (1 s), and the landing 2 s later, seen at the next 10 Hz state.
    assert landing.gesture_age_ms is not None
    assert 2.0 <= landing.gesture_age_ms / 1e3 <= 0.25 + 1.0 + 2.0 + 0.15, landing
    token = session.liveliness().declare_token(KEYS.alive("gesture", "test"))  # type: ignore[attr-defined]
    ends = time.monotonic() + 1.0
    while time.monotonic() < ends:
        feed()
        with contextlib.suppress(queue.Empty):
            assert states.get(timeout=0.02).flight != "flying"  # no take-off by itself
    token.undeclare()
