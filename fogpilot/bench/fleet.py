"""A fleet of cameras and drones as separate processes, for ``fogpilot bench e2e``.

Camera ``cam<i>`` pairs with drone ``cf<i>``; drones beyond the number of cameras hover
with no gesture input. Every camera has its own camera and gesture process. The drones:

  shared     (default) ``fogpilot sim --drones K`` processes of at most K (4) virtual
             Crazyflies each (one UDP port per drone; a sim is the drones' firmware, one
             thread: two of them let both cores run it), one ``fogpilot radio`` serving all
             N links, one ``fogpilot stabilizer`` hosting all N drones: ``sim-cf0-cf3``,
             ``sim-cf4-cf7``, ``radio-cf0-cf7``... (``sim-cf0`` etc. for one drone)
  per-drone  a virtual Crazyflie, radio and stabilizer process per drone (``sim-cf3``...)
"""

from __future__ import annotations

import re
import socket
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from fogpilot.core.bus import AliveWatcher
from fogpilot.core.processes import ManagedProcess, ProcessGroup, free_port, realtime_priority
from fogpilot.schemas import Keys


@dataclass
class Fleet:
    """Starts and stops the processes of ``cameras`` cameras and ``drones`` drones."""

    cameras: int
    drones: int
    clip: Path
    log_dir: Path
    layout: str = "shared"  # shared | per-drone
    drones_per_sim: int = 4  # shared layout: virtual Crazyflies per sim process
    radio_args: tuple[str, ...] = ()  # extra flags for every radio (e.g. --telemetry float)
    # Niceness of the gesture processes: they shed frames newest-wins when the cores are
    # full; the cameras (the 30 fps source) and the control path must not be the ones
    # that wait.
    gesture_nice: int = 0
    # SCHED_RR for every process, by role (core.processes.REALTIME_PRIORITY), when the
    # machine allows it: the order also decides who waits when the cores are full.
    realtime: bool = False

    @property
    def telemetry(self) -> str:
        args = list(self.radio_args)
        return args[args.index("--telemetry") + 1] if "--telemetry" in args else "dense"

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

    def _service(self, name: str, service: str, *args: str, nice: int = 0) -> None:
        argv = [service, *args, "--connect", self.endpoint, "--instance", name]
        self.group.start(name, argv, nice=nice, realtime=self._priority(service))
        self.alive_keys.append(Keys().alive(service, name))

    def _priority(self, service: str) -> int:
        return realtime_priority(service, self.realtime)

    def start_router(self) -> ManagedProcess:
        return self.group.start(
            "router",
            ["router", "--listen", self.endpoint, "--instance", "bench-router"],
            realtime=self._priority("router"),
        )

    def start_services(self, ready_timeout_s: float = 60.0) -> None:
        if self.layout == "shared":
            self._shared_drones(ready_timeout_s)
        elif self.layout == "per-drone":
            for uav in self.uavs:
                self._drone_processes([uav], ready_timeout_s)
        else:
            raise ValueError(f"unknown layout {self.layout!r}")
        for cam, uav in zip(self.cams, self.uavs, strict=False):
            self._service(
                f"gesture-{cam}",
                "gesture",
                "--cam",
                cam,
                "--uav",
                uav,
                "--log-level",
                "WARNING",
                nice=self.gesture_nice,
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

    def _shared_drones(self, ready_timeout_s: float) -> None:
        if not self.uavs:
            return
        uris: list[str] = []
        for first in range(0, len(self.uavs), self.drones_per_sim):
            uris += self._sim(self.uavs[first : first + self.drones_per_sim], ready_timeout_s)
        self._radio_and_stabilizer(self.uavs, uris)

    def _drone_processes(self, uavs: list[str], ready_timeout_s: float) -> None:
        """One sim, one radio and one stabilizer process for the drones ``uavs``."""
        self._radio_and_stabilizer(uavs, self._sim(uavs, ready_timeout_s))

    @staticmethod
    def _suffix(uavs: list[str]) -> str:
        return uavs[0] if len(uavs) == 1 else f"{uavs[0]}-{uavs[-1]}"

    def _sim(self, uavs: list[str], ready_timeout_s: float) -> list[str]:
        """A ``fogpilot sim`` for the drones ``uavs``; their URIs in order."""
        suffix = self._suffix(uavs)
        if len(uavs) == 1:
            listen = f"udp://127.0.0.1:{free_port(socket.SOCK_DGRAM)}"
        else:
            listen = "udp://127.0.0.1:0"  # every vehicle on a free port, read back below
        sim = self.group.start(
            f"sim-{suffix}",
            [
                "sim",
                "--listen",
                listen,
                "--drones",
                str(len(uavs)),
                "--uav",
                ",".join(uavs),
                "--log-level",
                "WARNING",
            ],
            realtime=self._priority("sim"),
        )
        if not sim.wait_for_log("ready", ready_timeout_s):
            raise RuntimeError(f"sim for {suffix} did not start:\n{sim.log_text()}")
        found = re.search(r"ready: listening on ((?:udp://\S+ ?)+)", sim.log_text())
        uris = found.group(1).split() if found else []
        if len(uris) != len(uavs):
            raise RuntimeError(f"sim for {suffix}: expected {len(uavs)} URIs:\n{sim.log_text()}")
        return uris

    def _radio_and_stabilizer(self, uavs: list[str], uris: list[str]) -> None:
        suffix = self._suffix(uavs)
        drones = (
            ["--uri", uris[0], "--uav", uavs[0]]
            if len(uavs) == 1
            else [a for uav, uri in zip(uavs, uris, strict=True) for a in ("--uav", f"{uav}={uri}")]
        )
        self._service(
            f"radio-{suffix}", "radio", *drones, *self.radio_args, "--log-level", "WARNING"
        )
        self._service(
            f"stabilizer-{suffix}",
            "stabilizer",
            "--uav",
            ",".join(uavs),
            "--log-level",
            "WARNING",
        )

    def processes_per_role(self) -> dict[str, int]:
        """How many processes of each kind (router, sim, radio, ...) the fleet runs."""
        return dict(Counter(name.split("-", 1)[0] for name in self.group.processes))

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

    def realtime_granted(self) -> dict[str, bool]:
        """Per running process: whether it is under SCHED_RR."""
        return {name: p.realtime_granted for name, p in self.group.processes.items()}

    def pids(self) -> dict[str, int]:
        return {name: p.pid for name, p in self.group.processes.items() if p.alive()}

    def stop(self) -> dict[str, int | None]:
        return self.group.stop_all(timeout=10.0)
