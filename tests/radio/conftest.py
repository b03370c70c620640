"""Fixtures of the radio integration tests: a real ``fogpilot sim`` and ``fogpilot radio``.

Every piece is its own process (router, sim, radio, publisher); the test process only
subscribes and publishes through its own zenoh session. Waits are on conditions with
deadlines, never bare sleeps.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Generic, TypeVar

import pytest
import zenoh

from fogpilot.bench.radio import start_sim
from fogpilot.core.processes import ManagedProcess
from fogpilot.schemas import DecodeError, LinkStatus, Message, ServiceStats, Telemetry, decode
from fogtest.harness import Harness

M = TypeVar("M", bound=Message)
UAV = "cf1"


@dataclass
class Recorder(Generic[M]):
    """Every decoded message on one key, with the monotonic receipt time (s)."""

    schema: type[M]
    items: list[tuple[float, M]] = field(default_factory=list)
    cond: threading.Condition = field(default_factory=threading.Condition)
    undecodable: int = 0  # e.g. a test's own put on a wildcard key that matches this one

    def __call__(self, sample: zenoh.Sample) -> None:
        try:
            message = decode(sample.payload.to_bytes(), self.schema)
        except DecodeError:
            self.undecodable += 1
            return
        with self.cond:
            self.items.append((time.monotonic(), message))
            self.cond.notify_all()

    def wait_for(
        self, predicate: Callable[[M], bool], timeout: float, after: float = 0.0
    ) -> tuple[float, M]:
        """The first message received after ``after`` (monotonic s) matching ``predicate``."""
        deadline = time.monotonic() + timeout
        index = 0
        with self.cond:
            while True:
                for at, message in self.items[index:]:
                    if at >= after and predicate(message):
                        return at, message
                index = len(self.items)
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    last = self.items[-1][1] if self.items else None
                    raise AssertionError(
                        f"no matching {self.schema.__name__} within {timeout} s; last: {last}"
                    )
                self.cond.wait(remaining)

    def since(self, after: float) -> list[tuple[float, M]]:
        with self.cond:
            return [(at, m) for at, m in self.items if at >= after]


@dataclass
class Rig:
    """A router, a sim and a radio, plus recorders of what the radio publishes."""

    harness: Harness
    sim: ManagedProcess
    radio: ManagedProcess
    uri: str
    telemetry: Recorder[Telemetry]
    link: Recorder[LinkStatus]
    stats: Recorder[ServiceStats]
    subscribers: list[Any]

    def wait_connected(self, timeout: float = 20.0) -> None:
        self.link.wait_for(lambda s: s.state == "connected", timeout)
        self.telemetry.wait_for(lambda t: True, timeout)

    def stream(self, make: Callable[[float], dict[str, Any]], rate_hz: float = 50.0) -> Streamer:
        """A Streamer of setpoints from this test process (start it with ``with``)."""
        return Streamer(self.publisher(f"fogpilot/uav/{UAV}/setpoint"), make, rate_hz)

    def radio_stats(
        self, predicate: Callable[[ServiceStats], bool], timeout: float = 10.0
    ) -> ServiceStats:
        """The first radio ServiceStats from now on that satisfies ``predicate``."""
        return self.stats.wait_for(predicate, timeout, after=time.monotonic())[1]

    def publisher(self, key: str) -> zenoh.Publisher:
        from fogtest.clients import matched_publisher

        return matched_publisher(self.harness.session, key)


@pytest.fixture
def make_rig(harness: Harness, tmp_path: Path) -> Iterator[Callable[..., Rig]]:
    subscribers: list[Any] = []

    def make(*radio_args: str, sim_args: tuple[str, ...] = ()) -> Rig:
        sim, uri = start_sim(harness.group, "sim", *sim_args)
        telemetry: Recorder[Telemetry] = Recorder(Telemetry)
        link: Recorder[LinkStatus] = Recorder(LinkStatus)
        stats: Recorder[ServiceStats] = Recorder(ServiceStats)
        session = harness.session
        for key, recorder in (
            (f"fogpilot/uav/{UAV}/telemetry", telemetry),
            (f"fogpilot/uav/{UAV}/link", link),
            ("fogpilot/stats/radio/radio", stats),
        ):
            subscribers.append(session.declare_subscriber(key, recorder))
        radio = harness.start(
            "radio", "radio", "--uri", uri, "--uav", UAV,
            "--toc-cache", str(tmp_path / "toc"), *radio_args, service="radio",
        )  # fmt: skip
        return Rig(harness, sim, radio, uri, telemetry, link, stats, subscribers)

    yield make
    for subscriber in subscribers:
        subscriber.undeclare()


class Streamer:
    """Publishes ``make(elapsed_s)`` Setpoints at ``rate_hz`` from a thread of the test."""

    def __init__(
        self,
        publisher: zenoh.Publisher,
        make: Callable[[float], dict[str, Any]],
        rate_hz: float = 50.0,
    ) -> None:
        self._publisher = publisher
        self._make = make
        self._period = 1.0 / rate_hz
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self.started = 0.0

    def _run(self) -> None:
        from fogpilot.schemas import Setpoint, encode

        seq = 0
        due = self.started = time.monotonic()
        while not self._stop.is_set():
            seq += 1
            fields = {"uav": UAV, "roll": 0.0, "pitch": 0.0, "yawrate": 0.0, "thrust": 0}
            fields.update(self._make(time.monotonic() - self.started))
            message = Setpoint.model_validate({"seq": seq, "stamp_ns": time.time_ns(), **fields})
            self._publisher.put(encode(message))
            due += self._period
            self._stop.wait(max(0.0, due - time.monotonic()))

    def __enter__(self) -> Streamer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5.0)
