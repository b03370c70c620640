"""A fleet of cameras and drones as separate processes, for ``fogpilot bench e2e``.

Camera ``cam<i>`` pairs with drone ``cf<i>``; drones beyond the number of cameras hover
with no gesture input. Every drone has its own virtual Crazyflie, radio and stabilizer.
"""

from __future__ import annotations

import socket
import time
from dataclasses import dataclass, field
from pathlib import Path

from fogpilot.core.bus import AliveWatcher
from fogpilot.core.processes import ManagedProcess, ProcessGroup, free_port
from fogpilot.schemas import Keys


@dataclass
class Fleet:
    """Starts and stops the processes of ``cameras`` cameras and ``drones`` drones."""

    cameras: int
    drones: int
    clip: Path
    log_dir: Path
    endpoint: str = field(default_factory=lambda: f"tcp/127.0.0.1:{free_port()}")
    group: ProcessGroup = field(init=False)
    alive_keys: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.group = ProcessGroup(self.log_dir)

    @property
    def uavs(self) -> list[str]:
        return [f"cf{i}" for i in range(self.drones)]

    @property
    def cams(self) -> list[str]:
        return [f"cam{i}" for i in range(self.cameras)]

    def _service(self, name: str, service: str, *args: str) -> None:
        self.group.start(name, [service, *args, "--connect", self.endpoint, "--instance", name])
        self.alive_keys.append(Keys().alive(service, name))

    def start_router(self) -> ManagedProcess:
        return self.group.start(
            "router", ["router", "--listen", self.endpoint, "--instance", "bench-router"]
        )

    def start_services(self, ready_timeout_s: float = 60.0) -> None:
        for uav in self.uavs:
            port = free_port(socket.SOCK_DGRAM)
            sim = self.group.start(
                f"sim-{uav}",
                [
                    "sim",
                    "--listen",
                    f"udp://127.0.0.1:{port}",
                    "--uav",
                    uav,
                    "--log-level",
                    "WARNING",
                ],
            )
            if not sim.wait_for_log("ready", ready_timeout_s):
                raise RuntimeError(f"sim for {uav} did not start:\n{sim.log_text()}")
            self._service(
                f"radio-{uav}",
                "radio",
                "--uri",
                f"udp://127.0.0.1:{port}",
                "--uav",
                uav,
                "--log-level",
                "WARNING",
            )
            self._service(f"stabilizer-{uav}", "stabilizer", "--uav", uav, "--log-level", "WARNING")
        for cam, uav in zip(self.cams, self.uavs, strict=False):
            self._service(
                f"gesture-{cam}", "gesture", "--cam", cam, "--uav", uav, "--log-level", "WARNING"
            )
            self._service(
                f"camera-{cam}",
                "camera",
                "--cam",
                cam,
                "--source",
                f"file:{self.clip}",
                "--loop",
                "--log-level",
                "WARNING",
            )

    def wait_alive(self, alive: AliveWatcher, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.group.dead():
                break
            if alive.wait_for(self.alive_keys, 0.5):
                return
        missing = sorted(set(self.alive_keys) - alive.alive())
        dead = {n: self.group.processes[n].log_text()[-2000:] for n in self.group.dead()}
        raise RuntimeError(f"not alive: {missing}; dead: {dead}")

    def pids(self) -> dict[str, int]:
        return {name: p.pid for name, p in self.group.processes.items() if p.alive()}

    def stop(self) -> dict[str, int | None]:
        return self.group.stop_all(timeout=10.0)
