"""The deployment on three hosts: camera box, fog server, radio host in network namespaces.

Each namespace runs its router (shipped config, mutual TLS between hosts, ACLs) and its
real services, configured the way the systemd units do it (FOGPILOT_ZENOH_CONFIG and
FOGPILOT_AUTH_FILE); the virtual Crazyflie runs on the radio host. A synthetic gesture
scene moves the drone's targets; cutting the fog <-> radio veth makes the radio fail safe;
restoring it recovers.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from fogpilot.core.processes import ManagedProcess, ProcessGroup
from fogtest.clients import wait_until
from fogtest.netns import Link, Netns, namespaces, netns_unavailable
from fogtest.secure import auth_file, make_pki, shipped_config

pytestmark = pytest.mark.slow
HOSTS = ("camera-box", "fog-server", "radio-host")
CAM_NET = ("10.250.1.1/30", "10.250.1.2/30")  # fog-server, camera-box
RADIO_NET = ("10.250.2.1/30", "10.250.2.2/30")  # fog-server, radio-host
PROBE = str(Path(__file__).resolve().parents[1] / "fogtest" / "probe.py")
FLY_TIMEOUT_S = 60.0
FAILSAFE_TIMEOUT_S = 20.0


def ip_of(cidr: str) -> str:
    return cidr.split("/")[0]


@pytest.fixture(scope="module")
def net() -> Iterator[Netns]:
    reason = netns_unavailable()
    if reason:
        pytest.skip(f"three-host test skipped: {reason}")
    with namespaces(*HOSTS) as net:
        net.connect("fog-server", "camera-box", *CAM_NET)
        net.connect("fog-server", "radio-host", *RADIO_NET)
        yield net


def write_configs(pki: Path, tmp: Path) -> dict[str, Path]:
    """Shipped configs; the uplinks name the fog server by its address (no DNS here)."""
    uplink = {"camera-box": ip_of(CAM_NET[0]), "radio-host": ip_of(RADIO_NET[0])}
    paths = {}
    for host in HOSTS:
        router = shipped_config(host, pki / host)
        if host in uplink:
            router["connect"]["endpoints"] = [f"tls/{uplink[host]}:7448"]
        paths[host] = tmp / f"{host}.json5"
        paths[host].write_text(json.dumps(router))
        paths[f"{host}-client"] = tmp / f"{host}-client.json5"
        paths[f"{host}-client"].write_text(json.dumps(shipped_config(f"{host}-client", pki)))
    return paths


class Hosts:
    """Start processes in the namespaces as their systemd units would."""

    def __init__(self, net: Netns, pki: Path, configs: dict[str, Path], group: ProcessGroup):
        self.net, self.pki, self.configs, self.group = net, pki, configs, group

    def start(self, host: str, name: str, user: str | None, *args: str) -> ManagedProcess:
        env = {"FOGPILOT_ZENOH_CONFIG": str(self.configs[f"{host}-client"])}
        if user is not None:
            env["FOGPILOT_AUTH_FILE"] = str(auth_file(self.pki, host, user))
        argv = self.net.python(host, "-m", "fogpilot", *args)
        return self.group.start(f"{host}-{name}", [], argv=argv, env=env)

    def probe(self, host: str, *args: str) -> ManagedProcess:
        auth = str(auth_file(self.pki, host, "operator"))
        argv = self.net.python(
            host, PROBE, "--connect", "tcp/127.0.0.1:7447", "--auth-file", auth, *args
        )
        return self.group.start(f"{host}-probe", [], argv=argv, env={"PYTHONPATH": "tests"})


def messages(probe: ManagedProcess, topic: str) -> list[dict[str, Any]]:
    lines = [ln[6:] for ln in probe.log_text().splitlines() if ln.startswith("PROBE ")]
    return [m for m in map(json.loads, lines) if m["topic"] == topic]


def await_message(
    probe: ManagedProcess,
    topic: str,
    predicate: Callable[[dict[str, Any]], bool],
    timeout: float,
    after: float = 0.0,
) -> dict[str, Any]:
    found: list[dict[str, Any]] = []

    def seen() -> bool:
        found[:] = [m for m in messages(probe, topic) if m["t"] > after and predicate(m)]
        return bool(found)

    if not wait_until(seen, timeout, 0.2):
        raise AssertionError(f"no matching {topic} in {timeout} s:\n{probe.log_text()[-3000:]}")
    return found[0]


FOLLOW_TIMEOUT_S = 5.0  # a 30 deg heading or 0.3 m altitude step is flown in ~1-2 s


def drone_follows(
    probe: ManagedProcess, since: float, moved: dict[str, Any]
) -> Callable[[dict[str, Any]], bool]:
    """Telemetry predicate: the drone has gone half way from where it was at ``since``
    toward the targets of ``moved`` (a StabilizerState)."""
    before = [m for m in messages(probe, "telemetry") if m["t"] <= since]
    assert before, "no telemetry before the gesture"
    origin = before[-1]
    if moved["yaw_target"] is not None and origin["yaw"] is not None:
        wanted = (moved["yaw_target"] - origin["yaw"] + 180.0) % 360.0 - 180.0
        if abs(wanted) > 5.0:
            return lambda m: (
                ((m["yaw"] - origin["yaw"] + 180.0) % 360.0 - 180.0) * wanted
                > (wanted * wanted / 2)
            )
    wanted_z = moved["z_target"] - origin["z"]
    return lambda m: m["z"] is not None and (m["z"] - origin["z"]) * wanted_z > wanted_z**2 / 4


def start_all(hosts: Hosts) -> tuple[ManagedProcess, ManagedProcess]:
    for host in HOSTS:
        auth = auth_file(hosts.pki, host, f"router-{host}")
        hosts.group.start(
            f"{host}-router",
            [],
            argv=hosts.net.python(
                host,
                "-m",
                "fogpilot",
                "router",
                "--config",
                str(hosts.configs[host]),
                "--auth-file",
                str(auth),
            ),
        )
    hosts.start("radio-host", "sim", None, "sim", "--listen", "udp://127.0.0.1:19850")
    hosts.start(
        "radio-host", "radio", "radio", "radio", "--uri", "udp://127.0.0.1:19850", "--uav", "cf1"
    )
    hosts.start("fog-server", "stabilizer", "stabilizer", "stabilizer", "--uav", "cf1")
    hosts.start("fog-server", "gesture", "gesture", "gesture", "--cam", "cam0", "--uav", "cf1")
    hosts.start(
        "camera-box", "camera", "camera", "camera", "--cam", "cam0", "--source", "synthetic:3"
    )
    fog = hosts.probe("fog-server", "--watch", "link,state,telemetry", "--control", "arm,takeoff")
    radio = hosts.probe("radio-host", "--watch", "link")
    return fog, radio


def test_gesture_flies_and_a_cut_link_fails_safe(net: Netns, tmp_path: Path) -> None:
    pki = make_pki(tmp_path / "pki", {"fog-server": [ip_of(CAM_NET[0]), ip_of(RADIO_NET[0])]})
    group = ProcessGroup(tmp_path / "logs")
    hosts = Hosts(net, pki, write_configs(pki, tmp_path), group)
    try:
        fog, radio = start_all(hosts)
        # Control crosses fog -> radio host; telemetry comes back; the stabilizer flies.
        flying = await_message(fog, "state", lambda m: m["flight"] == "flying", FLY_TIMEOUT_S)
        # A gesture of the synthetic scene (camera box -> fog) moves a target, and the
        # drone on the radio host follows it (its telemetry, back across both links).
        start = (flying["z_target"], flying["yaw_target"])
        moved = await_message(
            fog,
            "state",
            lambda m: m["flight"] == "flying" and (m["z_target"], m["yaw_target"]) != start,
            FLY_TIMEOUT_S,
            after=flying["t"],
        )
        # Targets slew toward the new goal: judge against where they settle.
        settled = await_message(fog, "state", lambda m: m["t"] > moved["t"] + 1.5, FOLLOW_TIMEOUT_S)
        await_message(fog, "telemetry", drone_follows(fog, moved["t"], settled),
                      FOLLOW_TIMEOUT_S, after=moved["t"])  # fmt: skip
        link: Link = net.links[1]
        link.set_up(False)
        cut = await_message(radio, "link", lambda m: m["failsafe"] != "none", FAILSAFE_TIMEOUT_S)
        assert cut["failsafe"] in ("level", "descend"), cut
        link.set_up(True)
        await_message(
            radio,
            "link",
            lambda m: m["failsafe"] == "none" and m["state"] == "connected",
            FAILSAFE_TIMEOUT_S,
            after=cut["t"],
        )
    finally:
        codes = group.stop_all()
        logs = "\n".join(f"--- {n}\n{p.log_text()[-2000:]}" for n, p in group.processes.items())
        bad = {n: c for n, c in codes.items() if c != 0}
        assert not bad, f"{bad}\n{logs}"
