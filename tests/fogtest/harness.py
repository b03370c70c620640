"""The multi-process test harness: services as real subprocesses around one router.

Readiness is a service's liveliness token (``fogpilot/alive/<service>/<instance>``),
never a sleep.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import zenoh

from fogpilot.core.bus import AliveWatcher
from fogpilot.core.processes import ManagedProcess, ProcessGroup

READY_TIMEOUT_S = 20.0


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
