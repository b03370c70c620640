"""The bus against a real router: QoS publishers, the trust boundary, newest-wins, liveliness."""

from __future__ import annotations

import json
import math
import queue
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import msgpack
import pytest
import zenoh

from fogpilot.core.bus import AliveWatcher, Bus, LatestSlot, open_session
from fogpilot.core.config import BusOptions, zenoh_config
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Keys, Setpoint, encode
from fogtest.clients import client_config, matched_publisher, wait_until
from fogtest.harness import Harness

NOW = time.time_ns()


def setpoint(seq: int, uav: str = "cf1", roll: float = 1.0) -> Setpoint:
    return Setpoint(uav=uav, seq=seq, stamp_ns=NOW, roll=roll, pitch=0.0, yawrate=0.0, thrust=30000)


@pytest.fixture
def bus(harness: Harness) -> Iterator[Bus]:
    stop = threading.Event()
    session = open_session(BusOptions(connect=(harness.endpoint,)), stop)
    assert session is not None
    stats = StatsRecorder("test", "t1")
    bus = Bus(session, Keys(), stats)
    yield bus
    bus.close()
    session.close()


def test_garbage_is_counted_and_never_reaches_the_handler(harness: Harness, bus: Bus) -> None:
    received: queue.Queue[Setpoint] = queue.Queue()
    bus.subscribe("fogpilot/uav/cf1/setpoint", Setpoint, received.put)
    bus.subscribe("fogpilot/uav/*/setpoint", Setpoint, received.put)
    raw = harness.session
    publisher = matched_publisher(raw, "fogpilot/uav/cf1/setpoint")
    bad_payloads = [
        b"",
        b"\x00\x01garbage",
        msgpack.packb({"v": 1, "uav": "cf1"}),
        msgpack.packb({**setpoint(1).model_dump(), "v": 1, "roll": math.nan}),
        msgpack.packb({**setpoint(1).model_dump(), "v": 1, "thrust": "max"}),
        msgpack.packb({**setpoint(1).model_dump(), "v": 7}),
        encode(setpoint(1, uav="cf2")),  # names another drone than its key
    ]
    for payload in bad_payloads:
        publisher.put(payload)
    raw.put("fogpilot/uav/*/setpoint", encode(setpoint(2)))  # wildcard put: ACL bypass
    publisher.put(encode(setpoint(3)))
    first = received.get(timeout=10)
    second = received.get(timeout=10)
    assert (first.seq, second.seq) == (3, 3)  # the one valid sample, seen by both subscribers
    assert wait_until(lambda: bus.stats.count("rejected", "setpoint") == 2 * 8, 10.0)
    assert received.empty()


def test_publisher_delivers_typed_messages(harness: Harness, bus: Bus) -> None:
    got: queue.Queue[bytes] = queue.Queue()
    harness.session.declare_subscriber(
        "fogpilot/uav/cf1/setpoint", lambda s: got.put(s.payload.to_bytes())
    )
    publisher = bus.publisher(bus.keys.setpoint("cf1"), Setpoint)
    matched_publisher(bus.session, "fogpilot/uav/cf1/setpoint").undeclare()
    # Setpoints are best effort ("drop" congestion control): on a loaded machine zenoh may
    # drop one after its 1 ms wait, so the check repeats the put until one arrives.
    puts = 0
    payload = None
    while payload is None and puts < 50:
        publisher.put(setpoint(5))
        puts += 1
        try:
            payload = got.get(timeout=0.2)
        except queue.Empty:
            continue
    assert payload is not None, f"none of {puts} best-effort puts arrived"
    fields = msgpack.unpackb(payload, raw=False)
    assert fields["seq"] == 5 and fields["v"] == 1
    assert bus.stats.count("published", "setpoint") == puts


def test_latest_slot_keeps_only_the_newest() -> None:
    stats = StatsRecorder("test", "t1")
    slot: LatestSlot[Setpoint] = LatestSlot(stats, "setpoint")
    for seq in range(5):
        slot.offer(setpoint(seq))
    taken = slot.take(0.1)
    assert taken is not None and taken.seq == 4
    assert slot.take(0.01) is None
    assert stats.count("dropped", "setpoint") == 4


def test_alive_watcher_sees_tokens_come_and_go(harness: Harness) -> None:
    watcher = AliveWatcher(harness.session, "fogpilot")
    other = zenoh.open(client_config(harness.endpoint))
    token = other.liveliness().declare_token("fogpilot/alive/test/x1")
    assert watcher.wait_for(["fogpilot/alive/test/x1"], 10)
    token.undeclare()
    assert watcher.wait_for(["fogpilot/alive/test/x1"], 10, gone=True)
    other.close()
    watcher.close()


def test_sessions_retry_a_lost_router_within_a_second_unless_a_config_file_says_otherwise(
    tmp_path: Path,
) -> None:
    retry = json.loads(zenoh_config(BusOptions()).get_json("connect/retry"))
    assert retry["period_init_ms"] <= 250 and retry["period_max_ms"] <= 1000
    own = tmp_path / "site.json5"
    own.write_text("{mode: 'client', connect: {retry: {period_init_ms: 2000}}}")
    from_file = json.loads(zenoh_config(BusOptions(config_file=own)).get_json("connect/retry"))
    assert from_file["period_init_ms"] == 2000  # a user's file is left alone
