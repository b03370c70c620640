"""A radio link outage mid-flight (``fogpilot sim --outage``): lost, back, drone safe.

The sim drops every packet both ways during each outage window, timed from its own start.
The pipeline's start-up time varies with the machine's load, so the sim is given several
outages and the test uses the first that begins once the drone hovers.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from datetime import datetime

import pytest

from fogtest.pipeline import LEVEL_DEG, Pipeline, landed, running

pytestmark = pytest.mark.slow

OUTAGE_S = 1.5
STARTS_S = (15.0, 25.0, 35.0, 45.0)  # s after the sim started
LOST_S = 1.0  # the radio declares the link lost after 0.5 s of silence (+ a watch period)
BACK_S = 5.0  # after the outage: reconnect, TOC from cache, log blocks


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Pipeline]:
    outages = [a for s in STARTS_S for a in ("--outage", f"{s}:{OUTAGE_S}")]
    with running(
        tmp_path_factory.mktemp("outage"), services=("radio", "stabilizer"), sim_args=outages
    ) as p:
        yield p


def sim_start(p: Pipeline) -> float:
    """Monotonic time of the sim's ready line (its outage clock starts right after)."""
    match = re.search(r"^(\S+ \S+) .*ready: listening", p.group.processes["sim"].log_text(), re.M)
    assert match, p.logs("sim")
    wall = datetime.strptime(match.group(1), "%Y-%m-%d %H:%M:%S,%f").timestamp()
    return wall - (time.time() - time.monotonic())


def test_outage_mid_flight_link_lost_then_connected_telemetry_resumes_drone_safe(
    pipeline: Pipeline,
) -> None:
    p = pipeline
    probe = p.require_probe()
    p.fly(0.5)
    started = sim_start(p)
    now = time.monotonic()
    nominal = next((started + s for s in STARTS_S if started + s > now + 0.5), None)
    assert nominal is not None, f"set-up took {now - started:.1f} s, past every outage"
    # The sim times its outages in simulated seconds, which fall behind the wall clock
    # when a loaded machine pauses it: the outage begins at ``nominal`` or later. So the
    # test waits for the first "lost" after the drone hovers and judges the radio from
    # the silence it saw itself (its last telemetry before "lost").
    last_outage = started + STARTS_S[-1] + OUTAGE_S
    at_lost, lost = probe.link.wait_for(
        lambda s: s.state == "lost", max(last_outage - now, 0.0) + LOST_S + 5.0, after=now,
        what="lost", context=p.logs,
    )  # fmt: skip
    heard = [at for at, _ in probe.telemetry.since(now - 5.0, at_lost)]
    assert heard, f"no telemetry before the outage\n{p.logs()}"
    begin = max(heard)
    assert begin >= nominal - 0.5, f"telemetry stopped {nominal - begin:.2f} s before any outage"
    assert at_lost - begin <= LOST_S, f"lost {at_lost - begin:.3f} s after the last telemetry"
    end = begin + OUTAGE_S  # at the earliest
    at_back, _ = probe.link.wait_for(
        lambda s: s.state == "connected", end + BACK_S - time.monotonic(), after=at_lost,
        what="connected again", context=p.logs,
    )  # fmt: skip
    at_tel, _ = probe.telemetry.wait_for(lambda t: True, 2.0, after=at_back, context=p.logs)
    assert at_back >= end - 0.1, "connected again while the outage was still on"
    # Safe: level the whole time, no fall, and afterwards either still flying or landed
    # (the stabilizer descends while telemetry is stale).
    probe.telemetry.wait_for(lambda t: True, 5.0, after=at_tel + 2.0)
    window = probe.telemetry.since(begin - 0.5, at_tel + 2.0)
    worst = max(max(abs(t.roll), abs(t.pitch)) for _, t in window)
    assert worst < LEVEL_DEG, f"tilt {worst:.1f} deg around the outage\n{p.logs()}"
    # No fall: the radio keeps a silent link and its setpoints flowing through a short
    # fade, so the firmware's 2 s watchdog never cuts the motors (a fall from 0.5 m
    # reaches 3 m/s; a controlled descent stays well under 1 m/s).
    sink = min((t.vz or 0.0) for _, t in window)
    assert sink > -1.0, f"fell at {sink:.2f} m/s during the outage\n{p.logs()}"
    after = probe.telemetry.latest()
    assert after is not None
    flying = (after.z or 0.0) > 0.3 and not landed(after)
    assert flying or landed(after), f"neither flying nor landed: {after}"
    for name in p.services:
        assert p.group.processes[name].alive(), f"{name} died\n{p.logs(name)}"
    print(
        f"outage at {begin - started:.0f} s: lost after {at_lost - begin:.3f} s ({lost.reason}),"
        f" connected {at_back - end:.3f} s after it ended, telemetry {at_tel - at_back:.3f} s "
        f"later; max tilt {worst:.2f} deg; then {'flying' if flying else 'landed, motors off'}"
    )
