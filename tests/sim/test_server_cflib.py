"""The real cflib client against ``fogpilot sim`` running as a separate process."""

from __future__ import annotations

import gc
import queue
import random
import socket
import threading
import time
import warnings
from collections.abc import Callable
from typing import Any

import pytest

from fogtest.cflib_logs import Sample, stream

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("cflib_drivers")]
SimFactory = Callable[..., Any]  # conftest.SimProcess
Connect = Callable[..., Any]  # conftest.connected


def collect(
    samples: queue.Queue[Sample], until: Callable[[Sample], bool], timeout: float
) -> list[Sample]:
    """Samples until one satisfies ``until`` (included); fails after ``timeout`` seconds."""
    out: list[Sample] = []
    deadline = time.monotonic() + timeout
    while (left := deadline - time.monotonic()) > 0:
        try:
            sample = samples.get(timeout=left)
        except queue.Empty:
            break
        out.append(sample)
        if until(sample):
            return out
    raise AssertionError(f"condition not met within {timeout} s; {len(out)} samples")


def send_for(cf: Any, seconds: float, roll: float, thrust: int) -> None:
    """Setpoints at 100 Hz for ``seconds``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        cf.commander.send_setpoint(roll, 0, 0, thrust)
        time.sleep(0.01)


def test_connect_log_params_and_setpoints(sim_factory: SimFactory, cf_connect: Connect) -> None:
    sim = sim_factory()
    with cf_connect(sim.uri) as scf:
        cf: Any = scf.cf
        toc = cf.log.toc.toc
        for group, names in {
            "stabilizer": ("roll", "pitch", "yaw", "thrust"),
            "stateEstimate": ("x", "y", "z", "vx", "vy", "vz"),
            "pid_rate": ("roll_outI", "pitch_outI", "yaw_outI"),
            "motor": ("m1", "m2", "m3", "m4"),
        }.items():
            assert set(names) <= set(toc[group]), group
        assert float(cf.param.get_value("pid_rate.roll_kp")) == 250.0
        assert float(cf.param.get_value("pid_attitude.yaw_kd")) == pytest.approx(0.35)
        samples = stream(cf, ("stabilizer.roll", "stabilizer.thrust", "pm.vbat", "gyro.x"))
        other = stream(cf, ("motor.m1", "motor.m4", "stateEstimate.z"))
        first = collect(samples, lambda s: True, 5.0)[0][0]
        got = collect(samples, lambda s: s[0] - first >= 1000, 5.0)
        assert 85 <= len(got) <= 110  # 100 Hz
        assert collect(other, lambda s: True, 2.0)
        # Kill the roll attitude loop through params: the drone then ignores roll setpoints.
        cf.param.set_value("pid_attitude.roll_kp", 0.0)
        cf.param.set_value("pid_attitude.roll_ki", 0.0)
        cf.commander.send_setpoint(0, 0, 0, 0)
        send_for(cf, 1.2, 10.0, 46000)  # climbs: thrust above hover
        dead = [s[1]["stabilizer.roll"] for s in _drain(samples)[-20:]]
        assert max(abs(r) for r in dead) < 2.0
        cf.param.set_value("pid_attitude.roll_kp", 6.0)
        send_for(cf, 0.8, 10.0, 38000)
        live = [s[1]["stabilizer.roll"] for s in _drain(samples)[-10:]]
        assert min(live) > 6.0, live


def _drain(samples: queue.Queue[Sample]) -> list[Sample]:
    out = []
    while True:
        try:
            out.append(samples.get_nowait())
        except queue.Empty:
            return out


def test_hover_setpoint_holds_height(sim_factory: SimFactory, cf_connect: Connect) -> None:
    sim = sim_factory()
    with cf_connect(sim.uri) as scf:
        cf: Any = scf.cf
        samples = stream(cf, ("stateEstimate.z", "stabilizer.thrust"))
        end = time.monotonic() + 3.0
        while time.monotonic() < end:
            cf.commander.send_hover_setpoint(0, 0, 0, 0.4)
            time.sleep(0.01)
        z = [s[1]["stateEstimate.z"] for s in _drain(samples)[-50:]]
        assert all(abs(h - 0.4) < 0.08 for h in z), z
        cf.commander.send_stop_setpoint()
        cf.commander.send_notify_setpoint_stop()


def test_fuzz_keeps_server_alive_and_counting(sim_factory: SimFactory, cf_connect: Connect) -> None:
    sim = sim_factory()
    host, port = sim.uri[len("udp://") :].rsplit(":", 1)
    rng = random.Random(4)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as fuzz:
        fuzz.connect((host, int(port)))
        for _ in range(3000):
            size = rng.choice((0, 1, 2, 5, 14, 17, 31, 32, 40, rng.randint(0, 64)))
            fuzz.send(bytes(rng.getrandbits(8) for _ in range(size)))
    with cf_connect(sim.uri) as scf:
        cf: Any = scf.cf
        samples = stream(cf, ("fogsim.malformed", "fogsim.rxCount"))
        _, values = collect(samples, lambda s: True, 3.0)[0]
        assert values["fogsim.malformed"] > 100
        assert values["fogsim.rxCount"] > 300  # the kernel may drop some of the burst
    assert sim.proc.poll() is None


def test_new_client_resets_log_blocks(sim_factory: SimFactory, cf_connect: Connect) -> None:
    sim = sim_factory()
    host, port = sim.uri[len("udp://") :].rsplit(":", 1)
    with cf_connect(sim.uri) as scf:
        cf: Any = scf.cf
        samples = stream(cf, ("stabilizer.roll",))
        collect(samples, lambda s: True, 3.0)
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as other:
            other.settimeout(2.0)
            other.connect((host, int(port)))
            other.send(bytes((0x5C, 0x03)))  # log TOC info from a new source port
            reply = other.recv(64)
            assert reply[0] >> 4 == 5 and reply[1] == 3
            _drain(samples)
            other.settimeout(0.3)
            with pytest.raises(TimeoutError):  # the new client has no blocks: silence
                other.recv(64)
        assert _drain(samples) == []  # and the old client's stream is gone


def test_link_outage_stops_then_resumes_telemetry(
    sim_factory: SimFactory, cf_connect: Connect
) -> None:
    sim = sim_factory("--outage", "2.0:1.0")
    with cf_connect(sim.uri) as scf:
        cf: Any = scf.cf
        samples = stream(cf, ("pm.vbat",))
        got = collect(samples, lambda s: s[0] >= 3500, 8.0)
    stamps = [s[0] for s in got]
    assert any(t < 2000 for t in stamps)
    assert not any(2000 <= t < 3000 for t in stamps)
    assert any(t >= 3000 for t in stamps)
    code, _ = sim.stop()
    assert code == 0
    line = sim.wait_for_line(r"outage-dropped \d+", 2.0)
    assert line is not None and " outage-dropped 0" not in line, sim.log()


def _free_scan_port() -> int:
    for port in range(19850, 19860):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            try:
                probe.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    pytest.skip("every scan port 19850-19859 is taken")


def test_scan_interfaces_finds_it(sim_factory: SimFactory) -> None:
    import cflib.crtp

    port = _free_scan_port()
    sim = sim_factory("--listen", f"udp://127.0.0.1:{port}")
    found: queue.Queue[list[list[str]]] = queue.Queue()
    # cflib 0.1.34's UDP scan leaks the socket of every port that refuses the probe; the
    # ResourceWarnings are its, not ours, so they are muted for the scan only.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        scan = threading.Thread(target=lambda: found.put(cflib.crtp.scan_interfaces()), daemon=True)
        scan.start()
        result = found.get(timeout=10.0)
        scan.join(5.0)
        gc.collect()
    uris = [entry[0] for entry in result]
    assert sim.uri in uris
    assert sim.proc.poll() is None
