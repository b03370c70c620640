"""Multi-process test harness: a router on a free port, services as real subprocesses.

Readiness is the service's liveliness token (``fogpilot/alive/<service>/<instance>``),
never a sleep. Every child is stopped with SIGTERM at teardown and must exit 0, unless the
test killed it on purpose (``harness.expect_exit(name, code)``).
"""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import zenoh

from fogpilot.core.bus import AliveWatcher, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.processes import ManagedProcess, ProcessGroup, free_port

READY_TIMEOUT_S = 20.0


def client_config(endpoint: str) -> zenoh.Config:
    """A plain zenoh client of the test router: loopback only, no multicast scouting."""
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([endpoint]))
    config.insert_json5("scouting/multicast/enabled", "false")
    return config


@dataclass
class Harness:
    """Processes of one test and a zenoh session to watch them."""

    group: ProcessGroup
    endpoint: str
    session: zenoh.Session
    alive: AliveWatcher
    expected: dict[str, set[int]] = field(default_factory=dict)

    def start(
        self,
        name: str,
        *args: str,
        service: str | None = None,
        instance: str | None = None,
        wait: bool = True,
        env: dict[str, str] | None = None,
    ) -> ManagedProcess:
        """Start ``fogpilot ARGS --connect <router> --instance <name>`` and wait until alive."""
        instance = instance or name
        argv = [*args, "--connect", self.endpoint, "--instance", instance]
        process = self.group.start(name, argv, env=env)
        if wait:
            self.wait_alive(service or args[0], instance, process)
        return process

    def wait_alive(
        self,
        service: str,
        instance: str,
        process: ManagedProcess | None = None,
        timeout: float = READY_TIMEOUT_S,
    ) -> None:
        key = f"fogpilot/alive/{service}/{instance}"
        if not self.alive.wait_for([key], timeout):
            log = process.log_text() if process else ""
            raise AssertionError(f"{key} not alive within {timeout} s\n--- log ---\n{log}")

    def expect_exit(self, name: str, *codes: int) -> None:
        self.expected[name] = set(codes)


def _start_router(group: ProcessGroup, name: str = "router") -> tuple[ManagedProcess, str]:
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    process = group.start(name, ["router", "--listen", endpoint, "--instance", name])
    return process, endpoint


@pytest.fixture
def router_endpoint(tmp_path: Path) -> Iterator[tuple[ProcessGroup, str]]:
    group = ProcessGroup(tmp_path / "logs")
    process, endpoint = _start_router(group)
    try:
        yield group, endpoint
    finally:
        group.stop_all()
        assert process.returncode == 0, process.log_text()


@pytest.fixture
def harness(router_endpoint: tuple[ProcessGroup, str]) -> Iterator[Harness]:
    group, endpoint = router_endpoint
    stop = threading.Event()
    timer = threading.Timer(READY_TIMEOUT_S, stop.set)
    timer.start()
    session = open_session(BusOptions(connect=(endpoint,)), stop)
    timer.cancel()
    assert session is not None, "router did not come up\n" + group.processes["router"].log_text()
    alive = AliveWatcher(session, "fogpilot")
    h = Harness(group, endpoint, session, alive)
    h.wait_alive("router", "router", group.processes["router"])
    try:
        yield h
    finally:
        alive.close()
        session.close()
        codes = {
            name: p.stop()
            for name, p in reversed(list(group.processes.items()))
            if name != "router"
        }
        for name, code in codes.items():
            allowed = h.expected.get(name, {0})
            assert code in allowed, (
                f"{name} exited {code}, expected {allowed}\n{group.processes[name].log_text()}"
            )


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """``hardware`` tests run only when a real device is named in the environment."""
    if os.environ.get("FOGPILOT_HW_URI") or os.environ.get("FOGPILOT_WEBCAM"):
        return
    skip = pytest.mark.skip(
        reason="needs a real Crazyflie/webcam: set FOGPILOT_HW_URI or FOGPILOT_WEBCAM"
    )
    for item in items:
        if "hardware" in item.keywords:
            item.add_marker(skip)
