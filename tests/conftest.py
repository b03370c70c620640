"""Multi-process test harness: a router on a free port, services as real subprocesses.

Readiness is the service's liveliness token (``fogpilot/alive/<service>/<instance>``),
never a sleep. Every child is stopped with SIGTERM at teardown and must exit 0, unless the
test killed it on purpose (``harness.expect_exit(name, code)``).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from fogpilot.core.bus import AliveWatcher, open_session
from fogpilot.core.config import BusOptions
from fogpilot.core.processes import ManagedProcess, ProcessGroup, free_port
from fogtest.harness import READY_TIMEOUT_S, Harness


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
