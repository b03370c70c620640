"""Plain zenoh client configurations for tests: loopback, no multicast scouting."""

from __future__ import annotations

import json

import zenoh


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
    import time

    publisher = session.declare_publisher(key)
    deadline = time.monotonic() + timeout
    while not publisher.matching_status:
        if time.monotonic() > deadline:
            raise TimeoutError(f"no subscriber matched {key} within {timeout} s")
        time.sleep(0.01)
    return publisher
