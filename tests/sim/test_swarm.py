"""``fogpilot sim --drones N``: N independent virtual Crazyflies in one process, each on its
own UDP port, reached by unmodified cflib at the same time."""

from __future__ import annotations

import queue
import re
import time
from collections.abc import Callable
from typing import Any

import pytest

from fogpilot.sim.logblocks import LogBlocks
from fogpilot.sim.toc import Toc
from fogtest.cflib_logs import stream

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("cflib_drivers")]
SimFactory = Callable[..., Any]  # conftest.SimProcess
Connect = Callable[..., Any]  # conftest.connected


def _drain(samples: queue.Queue[tuple[int, dict[str, Any]]]) -> list[tuple[int, dict[str, Any]]]:
    out = []
    while not samples.empty():
        out.append(samples.get_nowait())
    return out


def _uris(sim: Any) -> list[str]:
    line = sim.wait_for_line(r"ready: listening on", 5.0)
    assert line is not None
    return re.findall(r"udp://\S+", line)


def test_three_drones_one_process_each_its_own_port_and_state(
    sim_factory: SimFactory, cf_connect: Connect
) -> None:
    sim = sim_factory("--drones", "3", "--uav", "a,b,c")
    uris = _uris(sim)
    assert len(uris) == 3 and len(set(uris)) == 3
    assert sim.uri == uris[0]  # the single-drone ready pattern still finds the first
    with cf_connect(uris[0]) as first, cf_connect(uris[2]) as third:
        cf0: Any = first.cf
        cf2: Any = third.cf
        s0 = stream(cf0, ("stabilizer.thrust", "motor.m1", "stateEstimate.z"))
        s2 = stream(cf2, ("stabilizer.thrust", "motor.m1", "stateEstimate.z"))
        # Thrust-lock handshake and a climb on the third drone only.
        end = time.monotonic() + 1.5
        cf2.commander.send_setpoint(0, 0, 0, 0)
        while time.monotonic() < end:
            cf2.commander.send_setpoint(0, 0, 0, 45000)
            time.sleep(0.01)
        a, c = _drain(s0), _drain(s2)
        assert a and c
        assert all(v["motor.m1"] == 0 for _, v in a)
        assert c[-1][1]["motor.m1"] > 30000 and c[-1][1]["stateEstimate.z"] > 0.1
        # Both streams keep the 100 Hz period in firmware time, on the 10 ms grid.
        for samples in (a, c):
            stamps = [ts for ts, _ in samples]
            assert all(ts % 10 == 0 for ts in stamps), stamps[:10]
            assert all(b - a == 10 for a, b in zip(stamps, stamps[1:], strict=False)), stamps
        cf2.commander.send_stop_setpoint()
    code, _took = sim.stop()
    assert code == 0 and "stopped a:" in sim.log() and "stopped c:" in sim.log()


def test_log_blocks_fall_due_together_and_catch_up_when_late() -> None:
    blocks = LogBlocks(Toc([]), [lambda: 1.0, lambda: 2.0])
    for block_id, start_s in ((0, 0.0123), (1, 0.0171)):
        assert blocks.handle(bytes((6, block_id, 7, 0, 0)), start_s)[-1] == 0  # create
        assert blocks.handle(bytes((3, block_id, 1)), start_s)[-1] == 0  # start, 10 ms
    assert blocks.next_due_s() == pytest.approx(0.02)
    # Started 5 ms apart, both fall due on the same 10 ms slots: one wake-up, not two.
    assert len(blocks.due(0.02)) == 2 and len(blocks.due(0.03)) == 2
    # 30 ms late: the missed slots are still due one by one (the server samples each).
    assert [len(blocks.due(t)) for t in (0.06, 0.06, 0.06, 0.06)] == [2, 2, 2, 0]


def test_a_starved_swarm_pauses_instead_of_owing_seconds_of_physics() -> None:
    from fogpilot.sim.server import MAX_LAG_S, SimServer, _bound_lag
    from fogpilot.sim.vehicle import VirtualCrazyflie

    servers = [SimServer(VirtualCrazyflie(), ("127.0.0.1", 0)) for _ in range(2)]
    try:
        for server in servers:
            server._start = 100.0
            server.vehicle.advance(0.5)
        assert _bound_lag(servers, 100.0, 100.6) == 100.0  # 0.1 s behind: catch up
        start = _bound_lag(servers, 100.0, 102.0)  # 1.5 s behind: owes only MAX_LAG_S
        assert start == pytest.approx(100.0 + 1.5 - MAX_LAG_S)
        assert all(s._start == start and s.paused_s == pytest.approx(1.25) for s in servers)
        assert 102.0 - start - servers[0].vehicle.time_s == pytest.approx(MAX_LAG_S)
    finally:
        for server in servers:
            server.close()
