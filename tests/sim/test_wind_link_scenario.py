"""Wind statistics, link fault model, scenario files and the CLI flags."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import random
import socket
import statistics
from pathlib import Path

import pytest

from fogpilot.sim import cli
from fogpilot.sim.link import Direction, LinkFaults, LinkModel, Outage
from fogpilot.sim.scenario import load_scenario, scenario_from_dict
from fogpilot.sim.server import SimServer
from fogpilot.sim.vehicle import VirtualCrazyflie
from fogpilot.sim.wind import Gust, WindConfig, WindModel, dryden_scales


def test_dryden_scales_follow_mil_f_8785c() -> None:
    l_uv, l_w, s_uv, s_w = dryden_scales(1.0, 2.0, None)  # 1 m: clamped to 10 ft
    k = 0.177 + 0.000823 * 10.0
    assert l_w == pytest.approx(10 * 0.3048)
    assert l_uv == pytest.approx(10 / k**1.2 * 0.3048)
    assert s_w == pytest.approx(0.2) and s_uv == pytest.approx(0.2 / k**0.4)


def test_turbulence_has_the_requested_intensity() -> None:
    config = WindConfig(mean_ms=1.0, sigma_ms=0.5, direction_deg=90.0, airspeed_ms=20.0)
    wind = WindModel(config, random.Random(3))
    samples = [wind.sample(0.01 * i) for i in range(1, 60000)]
    along = [s[1] for s in samples]  # the mean blows toward +y
    assert statistics.fmean(along) == pytest.approx(1.0, abs=0.15)
    assert statistics.pstdev(along) == pytest.approx(0.5, rel=0.25)
    assert statistics.pstdev(s[0] for s in samples) == pytest.approx(0.5, rel=0.25)


def test_one_cosine_gust_shape() -> None:
    gust = Gust(start_s=1.0, duration_s=0.5, amplitude_ms=2.0, direction_deg=180.0)
    assert gust.speed(0.9) == 0.0 and gust.speed(1.6) == 0.0
    assert gust.speed(1.25) == pytest.approx(2.0)
    wind = WindModel(WindConfig(gusts=(gust,)), random.Random(0))
    wx, wy, _ = wind.sample(1.25)
    assert wx == pytest.approx(-2.0) and wy == pytest.approx(0.0, abs=1e-9)


def test_random_gusts_appear() -> None:
    wind = WindModel(WindConfig(random_gusts=True, gust_interval_s=1.0), random.Random(2))
    peak = max(math.hypot(*wind.sample(0.01 * i)[:2]) for i in range(1, 2000))
    assert 1.0 <= peak <= 3.0


def test_link_outage_loss_and_latency() -> None:
    faults = LinkFaults(latency_ms=10, jitter_ms=5, loss=0.5, outages=(Outage(1.0, 0.5),))
    link = LinkModel(faults, random.Random(1))
    assert link.delivery_time(Direction.UP, 1.2, streaming=False) is None
    requests = [link.delivery_time(Direction.DOWN, 2.0 + i * 1e-4, False) for i in range(50)]
    assert all(r is not None for r in requests)  # requests are never lost
    times = [r for r in requests if r is not None]
    assert times == sorted(times) and 2.010 <= times[0] <= 2.016
    streamed = [link.delivery_time(Direction.UP, 3.0, True) for _ in range(400)]
    lost = sum(s is None for s in streamed)
    assert 150 < lost < 250


def test_a_late_wake_up_sends_no_sample_taken_inside_an_outage() -> None:
    """One wake-up 1.2 s late spans a whole outage (2.0-3.0 s): the samples it catches up
    on carry their own times, and those taken inside the outage never reach the client."""
    clock = [0.0]
    faults = LinkFaults(outages=(Outage(2.0, 1.0),))
    server = SimServer(VirtualCrazyflie(), ("127.0.0.1", 0), faults, clock=lambda: clock[0])
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.bind(("127.0.0.1", 0))
    client.setblocking(False)  # loopback sendto has delivered by the time process() returns
    stamps: list[int] = []
    try:
        server._client = client.getsockname()[:2]
        blocks = server.protocol.log_blocks
        assert blocks.handle(bytes((6, 0, 7, 0, 0)), 0.0)[-1] == 0  # create block 0
        assert blocks.handle(bytes((3, 0, 1)), 0.0)[-1] == 0  # start it at 10 ms
        for t in (1.0, 1.9, 3.1):  # the last wake-up comes 1.2 s late
            clock[0] = t
            server.process(readable=False)
            with contextlib.suppress(BlockingIOError):
                while True:  # CRTP header, then block id and a 24-bit stamp (ms)
                    stamps.append(int.from_bytes(client.recv(64)[2:5], "little"))
    finally:
        client.close()
        server.close()
    assert server.link.counters.outage_dropped == 100
    assert stamps and max(t for t in stamps if t < 2000) >= 1900 and max(stamps) >= 3090
    assert not [t for t in stamps if 2000 <= t < 3000], stamps


def test_scenario_file_round_trip(tmp_path: Path) -> None:
    doc = {
        "seed": 7,
        "payload": {"grams": 5, "x_mm": 21.2, "y_mm": -21.2},
        "wind": {"mean_ms": 1.0, "gusts": [{"start_s": 5, "duration_s": 0.5, "amplitude_ms": 2}]},
        "link": {"latency_ms": 10, "outages": [{"start_s": 10, "duration_s": 1.5}]},
    }
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    sc = load_scenario(path)
    assert sc.seed == 7 and sc.payload is not None and sc.payload.y_m == pytest.approx(-0.0212)
    assert sc.wind.gusts[0].amplitude_ms == 2 and sc.link.outages == (Outage(10, 1.5),)
    v = sc.vehicle()
    assert v.physics.mass.mass_kg == pytest.approx(v.params.mass_kg + 0.005)
    with pytest.raises(ValueError, match="unknown keys"):
        scenario_from_dict({"wnd": {}})


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    return parser.parse_args(argv)


def test_cli_flags_override_the_scenario(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"seed": 3, "link": {"latency_ms": 20}}))
    args = parse(
        "--scenario",
        str(path),
        "--payload-g",
        "5",
        "--payload-at",
        "30,-10",
        "--wind",
        "1.5,0.4",
        "--gusts",
        "--seed",
        "9",
        "--loss",
        "0.1",
        "--outage",
        "2:1",
        "--outage",
        "5:0.5",
    )
    sc = cli.build_scenario(args)
    assert sc.seed == 9 and sc.link.latency_ms == 20 and sc.link.loss == 0.1
    assert sc.link.outages == (Outage(2, 1), Outage(5, 0.5))
    assert sc.payload is not None and (sc.payload.x_m, sc.payload.y_m) == (0.03, -0.01)
    assert sc.wind.mean_ms == 1.5 and sc.wind.sigma_ms == 0.4 and sc.wind.random_gusts
    with pytest.raises(SystemExit):
        parse("--outage", "2")


def test_help_teaches_units_and_examples() -> None:
    assert cli.__doc__ is not None
    for needle in ("examples:", "--payload-at", "udp://127.0.0.1:19850", "grams", "ready"):
        assert needle in cli.__doc__
