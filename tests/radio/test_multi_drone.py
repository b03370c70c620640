"""Several drones per process: one ``fogpilot sim --drones 3``, one ``fogpilot radio`` serving
all three links (cflib over udp://127.0.0.1), one ``fogpilot stabilizer`` hosting all three,
around a real zenoh router. Each drone keeps its own keys, link, telemetry and flight: a
take-off of one leaves the others on the floor, a stop of one leaves the others flying.
"""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any

import pytest
import zenoh

from fogpilot.core.processes import ManagedProcess
from fogpilot.schemas import (
    Control,
    LinkStatus,
    ServiceStats,
    Setpoint,
    StabilizerState,
    Telemetry,
    encode,
)
from fogtest.clients import matched_publisher
from fogtest.harness import Harness
from fogtest.pipeline import Series

pytestmark = pytest.mark.slow

UAVS = ("d0", "d1", "d2")
READY = re.compile(r"ready: listening on ((?:udp://\S+ ?)+)")


def _swarm_sim(harness: Harness) -> tuple[ManagedProcess, list[str]]:
    sim = harness.group.start(
        "sim", ["sim", "--drones", str(len(UAVS)), "--uav", ",".join(UAVS), "--listen",
                "udp://127.0.0.1:0"],
    )  # fmt: skip
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and sim.alive():
        match = READY.search(sim.log_text())
        if match:
            return sim, match.group(1).split()
        time.sleep(0.05)
    raise AssertionError("swarm sim not ready:\n" + sim.log_text())


class Drones:
    """Recorders of every drone's telemetry, link and setpoints, and its control."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session
        self.subscribers: list[Any] = []
        self.telemetry = {u: self._record(f"fogpilot/uav/{u}/telemetry", Telemetry) for u in UAVS}
        self.link = {u: self._record(f"fogpilot/uav/{u}/link", LinkStatus) for u in UAVS}
        self.setpoints = {u: self._record(f"fogpilot/uav/{u}/setpoint", Setpoint) for u in UAVS}
        self.state = {u: self._record(f"fogpilot/uav/{u}/state", StabilizerState) for u in UAVS}
        self._control: dict[str, zenoh.Publisher] = {}
        self._seq = 0

    def _record(self, key: str, schema: Any) -> Any:
        recorder: Series[Any] = Series(schema)
        self.subscribers.append(self.session.declare_subscriber(key, recorder))
        return recorder

    def control(self, uav: str, action: str, height: float | None = None) -> None:
        if uav not in self._control:
            self._control[uav] = matched_publisher(self.session, f"fogpilot/uav/{uav}/control")
        self._seq += 1
        message = Control(
            uav=uav, seq=self._seq, stamp_ns=time.time_ns(), action=action, height=height
        )
        self._control[uav].put(encode(message))

    def close(self) -> None:
        for subscriber in self.subscribers:
            subscriber.undeclare()


def test_one_sim_radio_and_stabilizer_process_for_three_drones(
    harness: Harness, tmp_path: Path
) -> None:
    sim, uris = _swarm_sim(harness)
    assert len(uris) == len(UAVS) and len(set(uris)) == len(UAVS)
    drones = Drones(harness.session)
    stats: Series[ServiceStats] = Series(ServiceStats)
    drones.subscribers.append(
        harness.session.declare_subscriber("fogpilot/stats/radio/radio", stats)
    )
    try:
        uav_args = [a for u, uri in zip(UAVS, uris, strict=True) for a in ("--uav", f"{u}={uri}")]
        harness.start(
            "radio", "radio", *uav_args, "--toc-cache", str(tmp_path / "toc"), service="radio"
        )
        stabilizer = harness.start(
            "stabilizer", "stabilizer", "--uav", ",".join(UAVS), service="stabilizer"
        )

        def logs() -> str:
            states = {}
            for _, m in drones.state["d1"].since(0.0):
                states.setdefault((m.flight, m.reason), m)
            return "\n".join(map(str, states.values())) + (
                stabilizer.log_text()[-3000:] + harness.group.processes["radio"].log_text()[-3000:]
            )

        for uav in UAVS:
            drones.link[uav].wait_for(lambda s: s.state == "connected", 30.0, 0.0)
            _, first = drones.telemetry[uav].wait_for(lambda t: True, 10.0, 0.0)
            assert first.uav == uav
            drones.setpoints[uav].wait_for(lambda s: True, 10.0, 0.0)

        # Every drone streams at its own 100 Hz log period (counted in firmware time) in
        # the dense layout: the fast fields in every message, the slow ones carried along.
        for uav in UAVS:
            start = time.monotonic()
            _, t0 = drones.telemetry[uav].wait_for(lambda t: t.drone_ms is not None, 5.0, start)
            _, t1 = drones.telemetry[uav].wait_for(
                lambda t, t0=t0: (t.drone_ms or 0) - (t0.drone_ms or 0) >= 1000, 10.0, start
            )
            window = [
                m
                for _, m in drones.telemetry[uav].since(start)
                if (t0.drone_ms or 0) < (m.drone_ms or 0) <= (t1.drone_ms or 0)
            ]
            assert 90 <= len(window) <= 101, (uav, len(window))
            assert {m.seq for m in window} == set(range(window[0].seq, window[-1].seq + 1))
            for name in ("z", "vz", "gyro_z", "rate_roll_outi", "att_pitch_outi", "acc_z"):
                assert getattr(window[-1], name) is not None, (uav, name)
            assert window[-1].vbat is not None and window[-1].m1 is not None

        # Take off d1 only: it climbs, the others stay on the floor with motors off.
        drones.control("d1", "arm")
        drones.telemetry["d1"].wait_for(lambda t: True, 5.0, time.monotonic())
        drones.control("d1", "takeoff", 0.5)
        drones.telemetry["d1"].wait_for(lambda t: (t.z or 0.0) > 0.35, 15.0, 0.0, context=logs)
        now = time.monotonic()
        for uav in ("d0", "d2"):
            _, t = drones.telemetry[uav].wait_for(lambda t: True, 5.0, now)
            assert (t.z or 0.0) < 0.05 and t.thrust == 0, (uav, t)

        # Take off d2 as well, then stop d1: d2 keeps flying, d1 drops its motors.
        drones.control("d2", "arm")
        drones.telemetry["d2"].wait_for(lambda t: True, 5.0, time.monotonic())
        drones.control("d2", "takeoff", 0.5)
        drones.telemetry["d2"].wait_for(lambda t: (t.z or 0.0) > 0.35, 15.0, 0.0, context=logs)
        drones.control("d1", "stop")
        drones.telemetry["d1"].wait_for(lambda t: t.thrust == 0, 5.0, time.monotonic())
        later = time.monotonic() + 1.0
        _, t2 = drones.telemetry["d2"].wait_for(lambda t: True, 5.0, later)
        assert (t2.z or 0.0) > 0.3, t2

        # One process, one ServiceStats: the setpoints of all three drones are counted.
        radio = stats.wait_for(lambda s: s.received.get("setpoint", 0) > 0, 10.0, 0.0)[1]
        assert radio.received.get("setpoint", 0) > 0
        assert sim.alive()
    finally:
        drones.close()
