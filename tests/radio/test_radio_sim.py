"""The radio against a real ``fogpilot sim``: every piece is a separate process."""

from __future__ import annotations

import math
import signal
import time
from pathlib import Path
from typing import Any

import msgpack
import pytest

from fogpilot.bench.radio import publisher_argv
from fogpilot.schemas import Control, ParamResult, ParamUpdate, Setpoint, encode

pytestmark = pytest.mark.slow

HOVER = 43000  # a little above the sim's 30 g hover command (~40,100)


def flying(roll: float = 0.0) -> Any:
    """Zero thrust for 0.2 s (thrust-lock handshake upstream), then climb at ``roll``."""
    return lambda t: {} if t < 0.2 else {"roll": roll, "thrust": HOVER}


def test_telemetry_rate_fields_toc_cache_and_roll_response(make_rig: Any, tmp_path: Path) -> None:
    rig = make_rig()
    rig.wait_connected()
    start = time.monotonic()
    rig.telemetry.wait_for(lambda t: True, 10.0, after=start + 2.0)
    window = [m for at, m in rig.telemetry.since(start) if at < start + 2.0]
    # The rate is the drone's: counted on its firmware clock, so a loaded test machine
    # that delays delivery (not the product) cannot fail it; a lost packet still does.
    first_ms, last_ms = window[0].drone_ms, window[-1].drone_ms
    assert first_ms is not None and last_ms is not None
    span_s = (last_ms - first_ms) / 1000.0
    assert span_s >= 1.0, f"only {span_s:.2f} s of firmware time in 2 s"
    rate = (len(window) - 1) / span_s
    assert rate >= 95.0, f"{rate:.1f} Hz on the firmware clock"
    last = window[-1]
    for name in ("z", "vz", "gyro_x", "acc_z", "vbat", "rate_roll_outi", "att_roll_outi", "m1"):
        assert getattr(last, name) is not None, name
    assert last.drone_ms is not None
    assert list((tmp_path / "toc").glob("*.json")), "TOC cache not written"

    with rig.stream(flying(roll=10.0)) as stream:
        t_roll = stream.started + 0.2
        at, message = rig.telemetry.wait_for(lambda t: t.roll >= 8.0, 5.0, after=t_roll)
        assert at - t_roll < 0.5, f"10 deg roll showed after {at - t_roll:.3f} s ({message.roll})"


def _level(message: Any) -> bool:
    return abs(message.roll) < 3.0 and abs(message.pitch) < 3.0


def test_publisher_killed_mid_flight_levels_descends_and_stops(make_rig: Any) -> None:
    rig = make_rig("--failsafe-height", "attitude")
    rig.wait_connected()
    harness = rig.harness
    argv = publisher_argv(harness.endpoint, "pub", "--roll", "10", "--thrust", str(HOVER))
    publisher = harness.group.start("pub", [], argv=argv)
    harness.wait_alive("publisher", "pub", publisher)
    rig.telemetry.wait_for(lambda t: t.roll > 8.0, 10.0)
    publisher.signal(signal.SIGKILL)
    harness.expect_exit("pub", -signal.SIGKILL)
    killed = time.monotonic()

    at, _ = rig.telemetry.wait_for(_level, 3.0, after=killed)
    assert at - killed < 0.5, f"level after {at - killed:.3f} s"
    at_level, _ = rig.link.wait_for(lambda s: s.failsafe == "level", 3.0, after=killed)
    at_descend, _ = rig.link.wait_for(lambda s: s.failsafe == "descend", 5.0, after=killed)
    at_stop, _ = rig.link.wait_for(lambda s: s.failsafe == "stopped", 8.0, after=killed)
    # 0.2 s stale + 1.5 s level + 2 s thrust ramp; upper bounds are generous for CI load.
    assert 0.15 <= at_level - killed < 0.6
    assert 1.6 <= at_descend - killed < 2.4
    assert 3.6 <= at_stop - killed < 4.6
    descent = [m for at, m in rig.telemetry.since(at_descend + 0.3) if at < at_stop]
    assert descent and max(m.thrust for m in descent) < HOVER
    at, _ = rig.telemetry.wait_for(lambda t: t.m1 == 0 and t.thrust == 0, 2.0, after=at_stop)


def test_stream_stop_in_hover_descends_to_the_ground(make_rig: Any) -> None:
    rig = make_rig()
    rig.wait_connected()

    def hover(t: float) -> dict[str, Any]:
        return {} if t < 0.2 else {"kind": "hover", "z": 0.5}

    with rig.stream(hover):
        rig.telemetry.wait_for(lambda t: (t.z or 0) > 0.4, 10.0)
    stopped = time.monotonic()
    rig.link.wait_for(lambda s: s.failsafe == "level", 2.0, after=stopped)
    at_descend, _ = rig.link.wait_for(lambda s: s.failsafe == "descend", 4.0, after=stopped)
    at_stop, _ = rig.link.wait_for(lambda s: s.failsafe == "stopped", 8.0, after=stopped)
    # ~0.5 m at 0.3 m/s: about 1.5 s of descent after 1.7 s of waiting and level.
    assert 0.8 < at_stop - at_descend < 2.6
    _, landed = rig.telemetry.wait_for(lambda t: t.m1 == 0, 3.0, after=at_stop)
    assert (landed.z or 0.0) < 0.15


def test_two_second_outage_is_lost_then_reconnected(make_rig: Any) -> None:
    outage_at = 7.0  # s after the sim started: the radio is streaming by then
    rig = make_rig(sim_args=("--outage", f"{outage_at}:2"))
    sim_ready = time.monotonic()
    rig.wait_connected()
    assert time.monotonic() < sim_ready + outage_at - 1.0, "set-up took too long for this test"
    at_lost, lost = rig.link.wait_for(lambda s: s.state == "lost", outage_at + 3.0)
    assert "no packet" in lost.reason
    at_back, _ = rig.link.wait_for(lambda s: s.state == "connected", 10.0, after=at_lost)
    assert at_back - at_lost > 1.0  # not before the outage ended
    rig.telemetry.wait_for(lambda t: True, 5.0, after=at_back)
    assert rig.radio.alive()


def _raw(**overrides: object) -> bytes:
    fields: dict[str, object] = {
        "v": 1, "uav": "cf1", "seq": 1, "stamp_ns": 1,
        "roll": 0.0, "pitch": 0.0, "yawrate": 0.0, "thrust": 50000,
    }  # fmt: skip
    fields.update(overrides)
    return bytes(msgpack.packb({k: v for k, v in fields.items() if v is not None}))


BAD_SETPOINTS = [
    _raw(roll=math.nan),
    _raw(pitch=math.inf),
    _raw(yawrate=-math.inf),
    _raw(roll=120.0),
    _raw(thrust=70000),
    _raw(thrust="50000"),
    _raw(thrust=50000.0),
    _raw(roll=True),
    _raw(extra=1),
    _raw(v=2),
    _raw(v=None),
    _raw(uav="cf2"),
    _raw(kind="hover"),  # hover without z
    b"\x92\x01",
    b"not msgpack at all",
]


def test_bad_setpoints_params_and_wildcards_are_rejected(make_rig: Any) -> None:
    rig = make_rig()
    rig.wait_connected()
    session = rig.harness.session
    before = rig.radio_stats(lambda s: True)
    setpoints = rig.publisher("fogpilot/uav/cf1/setpoint")
    for payload in BAD_SETPOINTS:
        setpoints.put(payload)
    valid = Setpoint(uav="cf1", seq=2, stamp_ns=1, roll=0.0, pitch=0.0, yawrate=0.0, thrust=50000)
    session.put("fogpilot/uav/*/setpoint", encode(valid))
    session.put("fogpilot/uav/**", encode(valid))

    results = []
    session.declare_subscriber("fogpilot/uav/cf1/param_result", results.append)
    params = rig.publisher("fogpilot/uav/cf1/param")
    for seq, (name, value) in enumerate(
        [("motorPowerSet.enable", 1.0), ("pid_rate.roll_kp", 5000.0), ("pid_rate.roll_kp", 200.0)],
        start=1,
    ):
        params.put(encode(ParamUpdate(uav="cf1", seq=seq, stamp_ns=1, name=name, value=value)))

    # Counted per last key chunk: the "**" put reaches all three subscriptions of the radio.
    n_bad = len(BAD_SETPOINTS) + 1
    rejected_before = before.rejected.get("setpoint", 0)
    after = rig.radio_stats(
        lambda s: (
            s.rejected.get("setpoint", 0) - rejected_before >= n_bad
            and s.rejected.get("**", 0) >= 3
            and s.rejected.get("param_refused", 0) >= 2
        ),
    )
    assert after.rejected.get("setpoint", 0) - rejected_before == n_bad
    assert after.rejected.get("param_refused", 0) == 2
    # Sanity bound only (loaded CI): an idle radio must not spin waiting for setpoints.
    assert (after.cpu_percent or 0.0) < 60.0
    from fogpilot.schemas import decode

    deadline = time.monotonic() + 10
    while len(results) < 3 and time.monotonic() < deadline:
        rig.telemetry.wait_for(lambda t: True, 1.0, after=time.monotonic())
    answers = {
        r.request_seq: r for r in (decode(s.payload.to_bytes(), ParamResult) for s in results)
    }
    assert not answers[1].ok and "not an allowed" in answers[1].error
    assert not answers[2].ok and "outside" in answers[2].error
    assert answers[3].ok and answers[3].applied == pytest.approx(200.0)
    # Nothing reached the drone: it never spun a motor.
    since = rig.telemetry.since(0.0)
    # (the samples that break it, should it ever fail: it did once on a loaded machine).
    # A sample without motor values (m1 None: not logged in that packet) shows no spin.
    spun = [
        (round(at, 3), m.seq, m.m1, m.thrust)
        for at, m in since
        if (m.m1 is not None and m.m1 != 0) or m.thrust != 0
    ]
    assert since and not spun, spun


def test_stop_latches_until_arm_and_sigterm_exits_cleanly(make_rig: Any) -> None:
    rig = make_rig()
    rig.wait_connected()
    control = rig.publisher("fogpilot/uav/cf1/control")

    def act(action: str, seq: int) -> float:
        control.put(encode(Control(uav="cf1", seq=seq, stamp_ns=1, action=action)))  # type: ignore[arg-type]
        return time.monotonic()

    with rig.stream(flying()):
        rig.telemetry.wait_for(lambda t: (t.m1 or 0) > 20000, 10.0)
        stopped = act("stop", 1)
        at, _ = rig.telemetry.wait_for(lambda t: t.m1 == 0, 2.0, after=stopped)
        assert at - stopped < 0.3
        rig.link.wait_for(lambda s: s.failsafe == "stopped", 2.0, after=stopped)
        # The stream at flight thrust goes on, but the motors must stay off.
        rig.telemetry.wait_for(lambda t: True, 2.0, after=at + 0.5)
        assert all(m.m1 == 0 for t, m in rig.telemetry.since(at + 0.05))
        armed = act("arm", 2)
        rig.telemetry.wait_for(lambda t: (t.m1 or 0) > 20000, 3.0, after=armed)
        rig.link.wait_for(lambda s: s.failsafe == "none", 2.0, after=armed)

        terminated = time.monotonic()
        rig.radio.signal(signal.SIGTERM)
        assert rig.radio.wait(5.0) == 0, rig.radio.log_text()
        rig.link.wait_for(lambda s: s.state == "closed", 2.0, after=terminated)
    log = rig.radio.log_text()
    assert "sent stop setpoint and closed" in log
