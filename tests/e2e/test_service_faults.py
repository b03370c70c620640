"""Faults on a flying pipeline: kill -9 of every service in turn, a router restart.

One pipeline (synthetic camera, as ``fogpilot up``) flies for the whole module; each test
puts the drone back in the air first. Times are measured from the event the test caused
(the SIGKILL, the router being back) to what the drone or the bus shows:

- camera / gesture dead: nothing can command the drone any more. The stabilizer holds
  its targets (DESIGN.md: a stale gesture stream, or the gesture service's liveliness
  token gone, holds), then lands when the input does not come back (issue 7: landed
  within 5 s if the service does not return). After the restart the operator takes off
  again and gestures steer it.
- stabilizer dead: the radio's failsafe levels (0.2 s), holds, descends and stops: level
  within 0.5 s, on the ground with motors off within 5 s.
- radio dead: the firmware's watchdog levels at 500 ms and stops the motors at 2 s; seen
  by a listen-only cflib client of the sim (the radio was the only telemetry source).
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Iterator

import msgpack
import pytest
import zenoh

from fogpilot.core.bus import open_session
from fogpilot.core.config import BusOptions
from fogpilot.schemas import Control, Frame, ServiceStats, Setpoint, encode
from fogtest.pipeline import (
    CAM,
    HEADING_MOVED_DEG,
    KEYS,
    LANDED_Z_M,
    LEVEL_DEG,
    UAV,
    DroneObserver,
    DroneSample,
    FlightProbe,
    Pipeline,
    landed,
    level,
    response_time,
    running,
    wait_until,
)

pytestmark = pytest.mark.slow

HEIGHT_M = 0.5  # take-off height of `fogpilot up`
LEVEL_S = 0.5  # issue 7: level within 0.5 s of a kill
LANDED_S = 5.0  # issue 7: landed within 5 s if the service does not return
RESPONSE_S = 1.5  # issue 7: a gesture moves the drone within 1.5 s
RECONNECT_S = 2.0  # issue 7: everyone reconnects within 2 s of a router restart
GESTURE_STALE_S = 1.0  # stabilizer default: a gesture stream older than this is stale


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Pipeline]:
    # 5 cm altitude steps keep the drone near its 0.5 m take-off height whatever the
    # synthetic pilot does, so the 5 s landing bound is checked from a known height (the
    # radio's failsafe descends at 0.3 m/s); heading steps (30 deg) show gestures steer.
    options = {"stabilizer_args": ("--altitude-step", "0.05")}
    with running(tmp_path_factory.mktemp("faults"), **options) as p:
        yield p


def ensure_running(p: Pipeline, *names: str) -> None:
    for name in names:
        if not p.group.processes[name].alive():
            p.start_service(name)


def assert_level_after(p: Pipeline, killed: float, until: float) -> str:
    """Level within 0.5 s of ``killed`` and every telemetry sample level up to ``until``."""
    probe = p.require_probe()
    at, _ = probe.telemetry.wait_for(level, LEVEL_S, after=killed, what="level", context=p.logs)
    probe.telemetry.wait_for(lambda t: True, until - time.monotonic() + 2.0, after=until)
    window = probe.telemetry.since(killed + LEVEL_S, until)
    assert window, "no telemetry after the kill\n" + p.logs()
    worst = max(max(abs(t.roll), abs(t.pitch)) for _, t in window)
    assert worst < LEVEL_DEG, f"tilt {worst:.1f} deg after the kill\n{p.logs()}"
    return f"level {at - killed:.3f} s after the kill, max tilt {worst:.2f} deg"


def assert_gestures_steer(p: Pipeline, after: float, timeout: float = 20.0) -> str:
    """The next left/right stroke after ``after`` turns the drone within 1.5 s."""
    probe = p.require_probe()
    at, command = probe.gesture.wait_for(
        lambda g: not g.heartbeat and g.gesture in ("left", "right"),
        timeout,
        after=after,
        what="left/right stroke",
        context=p.logs,
    )
    took = response_time(probe, command.gesture, at, HEADING_MOVED_DEG, RESPONSE_S)
    assert took is not None, (
        f"{command.gesture} did not turn the drone {HEADING_MOVED_DEG} deg the commanded "
        f"way within {RESPONSE_S} s\n{p.logs()}"
    )
    return f"{command.gesture} {at - after:.1f} s after restart turned it in {took:.3f} s"


def assert_holds_then_lands(p: Pipeline, killed: float) -> str:
    """Level within 0.5 s, targets frozen while holding, then landed within 5 s."""
    probe = p.require_probe()
    at_landing, landing = probe.state.wait_for(
        lambda s: s.flight == "landing", LANDED_S, after=killed, what="landing",
        context=p.logs,
    )  # fmt: skip
    at_landed, _ = probe.telemetry.wait_for(
        landed, LANDED_S - (time.monotonic() - killed), after=at_landing, what="landed",
        context=p.logs,
    )  # fmt: skip
    report = assert_level_after(p, killed, at_landed)
    assert at_landing - killed >= GESTURE_STALE_S, (
        f"landed without holding first ({landing.reason!r}, gesture age "
        f"{landing.gesture_age_ms} ms)\n{p.logs()}"
    )
    frozen = probe.state.since(killed + GESTURE_STALE_S + 0.4, at_landing - 0.05)
    assert frozen, "no stabilizer state while holding\n" + p.logs()
    assert all(s.flight == "flying" for _, s in frozen), f"{frozen[-1]}\n{p.logs()}"
    yaws = [s.yaw_target or 0.0 for _, s in frozen]
    heights = [s.z_target or 0.0 for _, s in frozen]
    assert max(yaws) - min(yaws) < 0.5 and max(heights) - min(heights) < 0.01, frozen
    commands = [g for _, g in probe.gesture.since(killed + 0.2) if not g.heartbeat]
    assert not commands, f"gesture commands while dead: {commands}"
    return (
        f"{report}; held {at_landing - killed:.2f} s, landed {at_landed - killed:.2f} s "
        "after the kill"
    )


def _packed(fields: dict[str, object], **overrides: object) -> bytes:
    merged = {"v": 1, "seq": 1, "stamp_ns": 1, **fields, **overrides}
    return bytes(msgpack.packb({k: v for k, v in merged.items() if v is not None}))


NAN, INF = math.nan, math.inf
SETPOINT = {"uav": UAV, "roll": 0.0, "pitch": 0.0, "yawrate": 0.0, "thrust": 40000}
CONTROL = {"uav": UAV, "action": "land"}
TELEMETRY = {"uav": UAV, "roll": 0.0, "pitch": 0.0, "yaw": 0.0, "thrust": 40000.0, "z": 0.5}
GESTURE = {"uav": UAV, "cam": CAM, "gesture": "up"}
PARAM = {"uav": UAV, "name": "pid_rate.roll_ki", "value": 500.0}
RESULT = {"uav": UAV, "name": "pid_rate.roll_ki", "requested": 500.0, "ok": True}
FRAME = {"cam": CAM, "width": 2, "height": 2, "encoding": "bgr8", "data": bytes(12)}
JUNK = [b"", b"\x00\x01", b"not msgpack at all", b"\x92\x01", bytes(msgpack.packb([1, 2]))]


def _bad(base: dict[str, object], ident: str, cases: list[dict[str, object]]) -> list[bytes]:
    """Junk, then ``base`` broken one way at a time (and claiming another drone/camera)."""
    common: list[dict[str, object]] = [
        {"v": 2},
        {"v": None},
        {"seq": -1},
        {"stamp_ns": "now"},
        {"extra": 1},
        {ident: "other"},  # valid message, but for another id than the key's
    ]
    return JUNK + [_packed(base, **case) for case in common + cases]


# Key -> malformed payloads; every one must be rejected by whoever subscribes.
MALFORMED: dict[str, list[bytes]] = {
    KEYS.setpoint(UAV): _bad(
        SETPOINT,
        "uav",
        [
            {"roll": NAN},
            {"pitch": INF},
            {"roll": 120.0},
            {"thrust": 70000},
            {"thrust": "1"},
            {"thrust": 1.5},
            {"roll": True},
            {"kind": "hover"},
            {"kind": "flip"},
        ],
    ),
    KEYS.control(UAV): _bad(
        CONTROL,
        "uav",
        [
            {"action": "explode"},
            {"action": None},
            {"height": NAN},
            {"height": 10.0},
            {"action": "stop", "uav": "cf2"},
            {"source": "x" * 500},
        ],
    ),
    KEYS.telemetry(UAV): _bad(
        TELEMETRY,
        "uav",
        [{"roll": NAN}, {"yaw": 400.0}, {"z": INF}, {"thrust": -1.0}, {"m1": 1e6}],
    ),
    KEYS.gesture(UAV): _bad(
        GESTURE,
        "uav",
        [
            {"gesture": "jump"},
            {"confidence": 2.0},
            {"confidence": NAN},
            {"heartbeat": "yes"},
            {"cam": "bad/cam"},
        ],
    ),
    KEYS.param(UAV): _bad(
        PARAM, "uav", [{"name": "bad name"}, {"value": INF}, {"value": 1e12}, {"name": None}]
    ),
    KEYS.param_result(UAV): _bad(
        RESULT, "uav", [{"ok": "yes"}, {"requested": NAN}, {"applied": INF}]
    ),
    KEYS.frame(CAM): _bad(
        FRAME,
        "cam",
        [
            {"encoding": "png"},
            {"data": bytes(11)},
            {"width": 0},
            {"width": 1.5},
            {"encoding": "jpeg", "data": b"not a jpeg"},
            {"height": 100000},
            {"data": None},
        ],
    ),
}
VALID_STOP = encode(Control(uav=UAV, seq=99, stamp_ns=1, action="stop"))
VALID_FULL_THRUST = encode(
    Setpoint(uav=UAV, seq=99, stamp_ns=1, roll=30.0, pitch=0.0, yawrate=0.0, thrust=60000)
)
# Wildcard puts carrying messages that *would* be obeyed on a concrete key: a stop, full
# thrust at 30 deg roll. They must be refused as puts on a wildcard key.
WILDCARD: dict[str, bytes] = {
    "fogpilot/uav/*/setpoint": VALID_FULL_THRUST,
    "fogpilot/uav/*/control": VALID_STOP,
    "fogpilot/uav/cf1/*": VALID_STOP,
    "fogpilot/cam/*/frame": encode(
        Frame(cam=CAM, seq=1, stamp_ns=1, width=2, height=2, encoding="bgr8", data=bytes(12))
    ),
    "fogpilot/**": VALID_STOP,
}
SUBSCRIBED = {  # service -> the topics (last key chunk) it subscribes to
    "radio": ("setpoint", "control", "param"),
    "stabilizer": ("telemetry", "gesture", "control", "param_result"),
    "gesture": ("frame",),
}
FLOOD_ROUNDS = 10


def test_flood_of_malformed_messages_is_rejected_and_the_drone_flies_on(
    pipeline: Pipeline,
) -> None:
    p = pipeline
    ensure_running(p, "camera", "gesture", "stabilizer", "radio")
    p.fly(HEIGHT_M)
    assert p.session is not None
    probe = p.require_probe()
    before = {name: p.stats(name, lambda s: True) for name in SUBSCRIBED}
    publishers = {
        key: p.session.declare_publisher(
            key,
            congestion_control=zenoh.CongestionControl.BLOCK,
            reliability=zenoh.Reliability.RELIABLE,
        )
        for key in [*MALFORMED, *WILDCARD]
    }
    started = time.monotonic()
    try:
        for _ in range(FLOOD_ROUNDS):
            for key, payloads in MALFORMED.items():
                for payload in payloads:
                    publishers[key].put(payload)
            for key, payload in WILDCARD.items():
                publishers[key].put(payload)
    finally:
        for publisher in publishers.values():
            publisher.undeclare()
    flooded = time.monotonic()
    sent = {
        topic: FLOOD_ROUNDS * len(v)
        for topic, v in ((k.rsplit("/", 1)[1], v) for k, v in MALFORMED.items())
    }
    # Wildcard puts count under their own last chunk ("setpoint", "control", "*", "**")
    # once per matching subscription of the service.
    wild = {"setpoint": 1, "control": 1, "frame": 1}
    rises = {}
    for name, topics in SUBSCRIBED.items():
        start = before[name].rejected

        def risen(
            s: ServiceStats, topics: tuple[str, ...] = topics, start: dict[str, int] = start
        ) -> bool:
            return (
                all(
                    s.rejected.get(t, 0) - start.get(t, 0)
                    >= FLOOD_ROUNDS * (len(MALFORMED_BY_TOPIC[t]) + wild.get(t, 0))
                    for t in topics
                )
                and s.rejected.get("**", 0) - start.get("**", 0) >= FLOOD_ROUNDS
            )

        after = p.stats(name, risen, timeout=15.0)
        rises[name] = {t: after.rejected.get(t, 0) - start.get(t, 0) for t in (*topics, "*", "**")}
    # Nothing reached the drone: level, flying, no failsafe, motors never stopped.
    probe.telemetry.wait_for(lambda t: True, 5.0, after=flooded + 1.0)
    window = probe.telemetry.since(started, flooded + 1.0)
    worst = max(max(abs(t.roll), abs(t.pitch)) for _, t in window)
    assert worst < LEVEL_DEG, f"tilt {worst:.1f} deg during the flood"
    assert all(any((t.m1, t.m2, t.m3, t.m4)) for _, t in window), "motors stopped"
    states = probe.state.since(started, flooded + 1.0)
    assert states and all(s.flight == "flying" for _, s in states), [
        (round(at - started, 2), s.flight, s.reason, s.telemetry_age_ms)
        for at, s in states
        if s.flight != "flying"
    ]
    links = probe.link.since(started, flooded + 1.0)
    off = [
        (round(at - started, 2), s)
        for at, s in links
        if s.failsafe != "none" or s.state != "connected"
    ]
    assert not off, f"radio link or failsafe changed during the flood: {off[:5]}"
    for name in ("camera", *SUBSCRIBED):
        assert p.group.processes[name].alive(), f"{name} died\n{p.logs(name)}"
    print(
        f"flood: {sum(sent.values()) + FLOOD_ROUNDS * len(WILDCARD)} messages in "
        f"{flooded - started:.2f} s; rejected per service {rises}; max tilt {worst:.2f} deg"
    )


MALFORMED_BY_TOPIC = {k.rsplit("/", 1)[1]: v for k, v in MALFORMED.items()}


@pytest.mark.parametrize("service", ["camera", "gesture"])
def test_input_service_killed_drone_holds_lands_then_flies_and_steers_again(
    pipeline: Pipeline, service: str
) -> None:
    p = pipeline
    ensure_running(p, "camera", "gesture", "stabilizer", "radio")
    p.fly(HEIGHT_M)
    # Kill while the gesture stream is live: on a starved machine it can lapse before the
    # kill, and the hold would then start before the kill (seen once: landing 0.54 s after).
    p.require_probe().gesture.wait_for(
        lambda g: True, 10.0, after=time.monotonic(), what="gesture stream", context=p.logs
    )
    killed = p.kill(service)
    report = assert_holds_then_lands(p, killed)
    p.start_service(service)
    p.fly(HEIGHT_M)
    # Strokes during the take-off are ignored by design: count from the hover on.
    report += "; " + assert_gestures_steer(p, time.monotonic())
    print(f"{service} killed: {report}")


def test_stabilizer_killed_radio_lands_the_drone_then_it_flies_again(pipeline: Pipeline) -> None:
    p = pipeline
    ensure_running(p, "camera", "gesture", "stabilizer", "radio")
    p.fly(HEIGHT_M)
    probe = p.require_probe()
    z0 = probe.telemetry.latest()
    killed = p.kill("stabilizer")
    at_failsafe, _ = probe.link.wait_for(
        lambda s: s.failsafe == "level",
        LEVEL_S,
        after=killed,
        what="failsafe level",
        context=p.logs,
    )
    at_landed, _ = probe.telemetry.wait_for(
        landed, LANDED_S, after=killed, what="landed", context=lambda: p.logs("radio")
    )
    report = assert_level_after(p, killed, at_landed)
    report += (
        f"; radio failsafe level after {at_failsafe - killed:.3f} s; landed (z < {LANDED_Z_M}"
        f" m, motors off) {at_landed - killed:.3f} s after the kill from z "
        f"{z0.z if z0 else '?'}"
    )
    restarted = time.monotonic()
    p.start_service("stabilizer")
    at_sp, _ = probe.setpoint.wait_for(lambda s: True, 5.0, after=restarted, context=p.logs)
    p.fly(HEIGHT_M)
    report += f"; setpoints {at_sp - restarted:.2f} s after restart, re-armed and flying; "
    report += assert_gestures_steer(p, time.monotonic())
    print(f"stabilizer killed: {report}")


def _port_open(port: int) -> bool:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=0.2):
            return True
    except OSError:
        return False


def test_router_restart_every_service_reconnects_within_2_s(pipeline: Pipeline) -> None:
    p = pipeline
    ensure_running(p, "camera", "gesture", "stabilizer", "radio")
    p.fly(HEIGHT_M)
    router = p.group.processes["router"]
    stopped = time.monotonic()
    assert router.stop() == 0, p.logs("router")
    p.start_router()
    assert wait_until(lambda: _port_open(p.router_port), 20.0), p.logs("router")
    up = time.monotonic()
    # A fresh session sees what the services did, not how fast this test's own one
    # reconnects (checked separately below).
    session = open_session(BusOptions(connect=(p.endpoint,)), threading.Event())
    assert session is not None
    seen: dict[str, float] = {}

    def on_token(sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            seen.setdefault(str(sample.key_expr), time.monotonic())

    fresh = FlightProbe(session)
    tokens = session.liveliness().declare_subscriber("fogpilot/alive/**", on_token, history=True)
    try:
        keys = [p.alive_key(n) for n in ("router", *p.services)]
        wait_until(lambda: set(keys) <= set(seen), RECONNECT_S + 3.0)
        late = {k: round(seen[k] - up, 3) if k in seen else None for k in keys}
        flows = {
            "telemetry": fresh.telemetry,
            "setpoint": fresh.setpoint,
            "state": fresh.state,
            "gesture": fresh.gesture,
            "link": fresh.link,
        }
        first = {}
        for name, series in flows.items():
            at, _ = series.wait_for(lambda m: True, RECONNECT_S + 3.0, after=up, context=p.logs)
            first[name] = round(at - up, 3)
        report = f"router down {up - stopped:.2f} s; tokens back {late}; first message {first}"
        assert all(v is not None and v <= RECONNECT_S for v in late.values()), report
        assert all(v <= RECONNECT_S for v in first.values()), report
        # This test's own session (a client like the services) recovers as well.
        old = p.require_probe()
        at, _ = old.telemetry.wait_for(lambda t: True, RECONNECT_S, after=up, context=p.logs)
        report += f"; test session back after {at - up:.3f} s"
        # Safe throughout: the radio levelled while the bus was gone.
        during = old.telemetry.since(stopped, time.monotonic())
        worst = max((max(abs(t.roll), abs(t.pitch)) for _, t in during), default=0.0)
        assert worst < LEVEL_DEG, f"tilt {worst:.1f} deg around the restart\n{p.logs()}"
    finally:
        tokens.undeclare()
        fresh.close()
        session.close()
    for name in p.services:
        assert p.group.processes[name].alive(), f"{name} died\n{p.logs(name)}"
    p.fly(HEIGHT_M)  # still flying, or the radio's failsafe landed it and it flies again
    print(f"router restart: {report}")


def test_radio_killed_firmware_watchdog_levels_and_stops_then_radio_reconnects(
    pipeline: Pipeline,
) -> None:
    p = pipeline
    ensure_running(p, "camera", "gesture", "stabilizer", "radio")
    p.fly(HEIGHT_M)
    probe = p.require_probe()
    last_at, last = probe.telemetry.wait_for(lambda t: t.drone_ms is not None, 2.0)
    killed = p.kill("radio")
    assert last.drone_ms is not None
    # The drone's clock at the kill: the last telemetry's firmware time plus its age.
    kill_ms = last.drone_ms + (killed - last_at) * 1e3
    observer = DroneObserver(p.uri, p.toc_cache)
    connected_after = time.monotonic() - killed
    try:
        samples = observer.collect(
            lambda s: s.locked and s.landed and s.drone_ms > kill_ms + 2500, 10.0
        )
    finally:
        observer.close()
    assert samples, "the observer got no log data\n" + p.logs("sim")

    def since_kill(s: DroneSample) -> float:
        return (s.drone_ms - kill_ms) / 1e3

    first = samples[0]
    tilted = [s for s in samples if since_kill(s) >= LEVEL_S and not s.level]
    assert not tilted, f"not level after {LEVEL_S} s: {tilted[:3]}"
    stopped = next((s for s in samples if not any(s.motors)), None)
    on_ground = next((s for s in samples if s.landed), None)
    assert stopped is not None and on_ground is not None, samples[-1]
    # Watchdog stop at 2 s after the last setpoint; the radio resent at 100 Hz until
    # the kill, so allow one resend period plus a 10 ms log period.
    assert since_kill(stopped) <= 2.0 + 0.05, f"motors stopped {since_kill(stopped):.3f} s"
    assert stopped.locked or any(s.locked for s in samples), "watchdog stop not latched"
    assert since_kill(on_ground) <= LANDED_S, f"landed {since_kill(on_ground):.3f} s"
    running_before = [s for s in samples if since_kill(s) < 1.9]
    assert all(any(s.motors) for s in running_before), "motors cut before the 2 s watchdog"
    report = (
        f"observer connected {connected_after:.2f} s after the kill (first sample at "
        f"{since_kill(first):.2f} s, z {first.z:.2f} m); level from then on; motors stopped "
        f"and latched at {since_kill(stopped):.3f} s (z {stopped.z:.2f} m); on the ground "
        f"at {since_kill(on_ground):.3f} s"
    )
    # The radio returns: link up, telemetry again, and it shows the drone down and locked.
    restarted = time.monotonic()
    p.start_service("radio")
    at_link, _ = probe.link.wait_for(
        lambda s: s.state == "connected", 20.0, after=restarted, context=p.logs
    )
    at_tel, tel = probe.telemetry.wait_for(lambda t: True, 5.0, after=at_link, context=p.logs)
    assert landed(tel), tel
    report += f"; radio back: connected {at_link - restarted:.2f} s, telemetry z {tel.z:.3f}"
    # Reboot the drone (the watchdog latch holds until then) so the module can fly on.
    assert p.group.processes["sim"].stop() == 0
    sim = p.group.start("sim", ["sim", "--listen", p.uri, "--uav", UAV, *p.sim_args])
    assert sim.wait_for_log("ready", 30.0), p.logs("sim")
    rebooted = time.monotonic()
    # The radio is on the new drone once its telemetry comes from the new boot (a link
    # status "connected" may still be the old link's, until the radio notices it died).
    booted_ms = tel.drone_ms if tel.drone_ms is not None else 0
    probe.telemetry.wait_for(
        lambda t: t.drone_ms is not None and t.drone_ms < booted_ms,
        30.0,
        after=rebooted,
        what="from the rebooted drone",
        context=p.logs,
    )
    p.fly(HEIGHT_M)
    print(f"radio killed: {report}; after a reboot of the drone it flies again")
