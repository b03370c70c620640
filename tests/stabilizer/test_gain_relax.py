"""Rate gain back toward stock while the mixer clips the collective (mode ``trim``): the
raised ``pid_rate.*_ki`` slews down at its rate and no faster, stops at stock, is not
raised again meanwhile, and a load attached in hover climbs its altitude step sooner
(units: motor command units, units per deg, m, s)."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.config import RATE_KI_DEFAULT, StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import draw, fly, metrics, scenario
from fogpilot.services.stabilizer.gains import GainAdapter
from fogpilot.services.stabilizer.simloop import simulate

CLIPPED = (65535.0, 40000.0, 45000.0, 49465.0)  # 60000 asked, 10,000 taken off all four
ROOMY = (40000.0, 30000.0, 35000.0, 35000.0)


def est(t: float, thrust: float, motors: tuple[float, float, float, float]) -> Estimate:
    return Estimate(
        t=t, roll=0.0, pitch=-1.0, yaw=0.0, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=-1.0, yaw_raw=0.0, thrust=thrust, z=0.4, vz=0.0,
        rate_roll_outi=-12000.0, rate_pitch_outi=-22000.0, att_roll_outi=-55.0,
        att_pitch_outi=-58.0, motors=motors,
    )  # fmt: skip


RELAX = TrimConfig(ki_relax_per_s=1500.0)  # off by default


def test_relax_slews_down_to_stock_and_blocks_raises() -> None:
    cfg = RELAX
    gains = GainAdapter(cfg)
    gains.preload("pitch", 2000.0, 0.0)
    assert [r.value for r in gains.take_requests()] == [2000.0]
    gains.lowering = True
    written = []
    for k in range(1, 40):
        t = 0.1 * k
        gains.preload("pitch", 2000.0, t)  # the load detector asking again: refused
        gains.step("pitch", -30000.0, -59.0, t)  # integral at its limit: no raise either
        gains.relax("pitch", t)
        written += [r.value for r in gains.take_requests() if r.name == "pid_rate.pitch_ki"]
    drops = [a - b for a, b in zip([2000.0, *written], written, strict=False)]
    assert written[-1] == RATE_KI_DEFAULT and min(written) == RATE_KI_DEFAULT
    assert all(0.0 < d <= cfg.ki_relax_per_s * 2 * cfg.ki_send_every_s + 0.1 for d in drops)
    gains.lowering = False  # the collective has room again: raises are allowed
    gains.preload("pitch", 1200.0, 5.0)
    assert gains.axes["pitch"].sent == 1200.0


def pitch_gain_after(motors: tuple[float, float, float, float], seconds: float) -> float:
    """The pitch ki the trim correction runs after ``seconds`` in the air with the rate
    integral near its limit, the take-off preset (2000) written on the floor."""
    correction = TrimCorrection(dataclasses.replace(StabilizerConfig(), trim=RELAX))
    correction.on_takeoff(0.0)
    correction._lifting = False  # off the floor
    thrust = 60000.0 if motors is CLIPPED else 35000.0
    t = 0.0
    while t < seconds:
        t += 0.02
        correction.correct(Attitude(0.0, 0.0, 0.0), est(t, thrust, motors), t, True)
    return correction.gains.axes["pitch"].sent


def test_trim_relaxes_only_while_the_collective_is_clipped() -> None:
    assert TrimConfig().ki_relax_per_s == 0.0  # the default keeps the preset
    assert pitch_gain_after(CLIPPED, 0.5) < 2000.0 - 500.0
    assert pitch_gain_after(CLIPPED, 2.0) == RATE_KI_DEFAULT
    assert pitch_gain_after(ROOMY, 2.0) == 2000.0  # room on the busiest motor: kept


@pytest.mark.slow
def test_load_attached_in_hover_climbs_the_step_in_under_two_seconds() -> None:
    """Seed 1, run 99: 8 g at 40 mm attached at 3 s, busiest motor at 99.1 %, zero-torque
    climb bound 1.98 s. With ki held at the preset (the default) the drone hangs level at
    full motors (the busiest one clipped, 12,000 units taken off the collective) and the
    step takes 3.3 s; with the relax on (1500/s) the gain goes back to stock, the drone
    leans and drifts toward the load, the rotor drag of that drift carries part of the
    load's torque, and it climbs in < 2 s."""
    d = draw(99, 1)
    assert d.attach and d.feasible and d.busiest_motor_fraction > 0.99
    held = metrics(fly(d, "trim"), attached=True)  # the default: ki stays at the preset
    assert held["alt_step_s"] is not None and held["alt_step_s"] > 2.5
    relax = dataclasses.replace(StabilizerConfig(), trim=RELAX)
    run = simulate(dataclasses.replace(scenario(d, "trim"), config=relax))
    m = metrics(run, attached=True)
    assert not m["flipped"]
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 2.0
