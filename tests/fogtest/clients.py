"""Plain zenoh client configurations for tests: loopback, no multicast scouting."""

from __future__ import annotations

import json
import time
from collections.abc import Callable

import zenoh

from fogpilot.schemas import ServiceStats


def client_config(endpoint: str) -> zenoh.Config:
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([endpoint]))
    config.insert_json5("scouting/multicast/enabled", "false")
    return config


def matched_publisher(session: zenoh.Session, key: str, timeout: float = 10.0) -> zenoh.Publisher:
    """A publisher on ``key`` once at least one subscriber is known to match it.

    Replaces "sleep until the subscription has propagated" with the real condition.
    """
    publisher = session.declare_publisher(key)
    deadline = time.monotonic() + timeout
    while not publisher.matching_status:
        if time.monotonic() > deadline:
            raise TimeoutError(f"no subscriber matched {key} within {timeout} s")
        time.sleep(0.01)
    return publisher


def wait_for_stats(
    session: zenoh.Session,
    service: str,
    instance: str,
    predicate: Callable[[ServiceStats], bool],
    timeout: float = 15.0,
) -> ServiceStats:
    """The first ServiceStats of ``service/instance`` that satisfies ``predicate``."""
    import queue

    from fogpilot.schemas import decode

    got: queue.Queue[ServiceStats] = queue.Queue()
    subscriber = session.declare_subscriber(
        f"fogpilot/stats/{service}/{instance}",
        lambda sample: got.put(decode(sample.payload.to_bytes(), ServiceStats)),
    )
    deadline = time.monotonic() + timeout
    last: ServiceStats | None = None
    try:
        while (remaining := deadline - time.monotonic()) > 0:
            try:
                last = got.get(timeout=remaining)
            except queue.Empty:
                break
            if predicate(last):
                return last
    finally:
        subscriber.undeclare()
    raise AssertionError(f"no matching stats from {service}/{instance}; last: {last}")


def wait_until(predicate: Callable[[], bool], timeout: float, step: float = 0.02) -> bool:
    """Poll a condition until it holds (True) or ``timeout`` s pass (False): not a sleep to
    synchronise, it returns as soon as the condition is true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return predicate()
