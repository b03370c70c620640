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
from fogpilot.services.stabilizer.logic import Stabilizer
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


RELAX = TrimConfig(ki_relax_per_s=1500.0, relax_needs_catch=False)  # relax whenever clipped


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


def pitch_gain_after(
    motors: tuple[float, float, float, float],
    seconds: float,
    trim: TrimConfig = RELAX,
    caught: bool = False,
    correction: TrimCorrection | None = None,
) -> float:
    """The pitch ki the trim correction runs after ``seconds`` in the air with the rate
    integral near its limit, the take-off preset (2000) written on the floor; ``caught``:
    the hover observer caught a load arriving right after lift-off."""
    if correction is None:
        correction = TrimCorrection(dataclasses.replace(StabilizerConfig(), trim=trim))
    correction.on_takeoff(0.0)
    correction._lifting = False  # off the floor
    if caught:
        correction.on_load_caught(0.0)
    thrust = 60000.0 if motors is CLIPPED else 35000.0
    t = 0.0
    while t < seconds:
        t += 0.02
        correction.correct(Attitude(0.0, 0.0, 0.0), est(t, thrust, motors), t, True)
    return correction.gains.axes["pitch"].sent


def test_trim_relaxes_only_while_the_collective_is_clipped() -> None:
    assert pitch_gain_after(CLIPPED, 0.5) < 2000.0 - 500.0
    assert pitch_gain_after(CLIPPED, 2.0) == RATE_KI_DEFAULT
    assert pitch_gain_after(ROOMY, 2.0) == 2000.0  # room on the busiest motor: kept


def test_the_relax_waits_for_a_load_caught_in_this_flight() -> None:
    """A heavy take-off clips the collective too, and its lean is what the heavy-end tilt
    target judges: without a load caught in the air the preset stays; after one the gain
    slews back to stock; landing forgets the catch (the next flight starts without). (Off
    by default since the drag-relief lean, ``test_relief``: the relax at its former
    6000/s, gated as by default.)"""
    assert TrimConfig().ki_relax_per_s == 0.0 and TrimConfig().relax_needs_catch
    default = TrimConfig(ki_relax_per_s=6000.0)
    assert pitch_gain_after(CLIPPED, 2.0, default) == 2000.0  # heavy take-off: kept
    correction = TrimCorrection(dataclasses.replace(StabilizerConfig(), trim=default))
    assert pitch_gain_after(CLIPPED, 2.0, caught=True, correction=correction) == RATE_KI_DEFAULT
    assert pitch_gain_after(ROOMY, 2.0, default, caught=True) == 2000.0  # room: kept
    correction.on_ground(3.0)  # landed: stock gains back, the catch forgotten
    correction.take_requests()
    assert pitch_gain_after(CLIPPED, 2.0, correction=correction) == 2000.0


def test_the_stabilizer_passes_the_hover_observers_catch_to_the_correction() -> None:
    """The catch is the flight logic's (``HoverObserver.catches``); the trim correction
    hears of it on the next tick, and landing forgets it."""
    stab = Stabilizer()
    correction = stab.correction
    assert isinstance(correction, TrimCorrection)
    stab.flight.state = "flying"
    stab._was_airborne = True
    stab._flight_command(est(1.0, 35000.0, ROOMY), 1.0)
    assert not correction._load_caught
    stab.flight.hover_observer.catches += 1  # the observer took a weight step
    stab._flight_command(est(1.02, 35000.0, ROOMY), 1.02)
    assert correction._load_caught
    stab.flight.state = "armed"
    stab._after_transition(2.0)
    assert not correction._load_caught


@pytest.mark.slow
def test_load_attached_in_hover_climbs_the_step_in_under_two_seconds() -> None:
    """Seed 1, run 99: 8 g at 40 mm attached at 3 s, busiest motor at 99.1 %, zero-torque
    climb bound 1.98 s. With ki held at the preset and no drag-relief lean the drone hangs
    level at full motors (the busiest one clipped, 12,000 units taken off the collective)
    and the step takes > 2.5 s; by default the hover observer catches the load, the drone
    leans into the air whose rotor drag carries part of the load's torque (``relief``),
    and it climbs in < 2 s."""
    d = draw(99, 1)
    assert d.attach and d.feasible and d.busiest_motor_fraction > 0.99
    level = TrimConfig(ki_relax_per_s=0.0, relief_speed_ms=0.0)
    held_cfg = dataclasses.replace(StabilizerConfig(), trim=level)
    held = metrics(simulate(dataclasses.replace(scenario(d, "trim"), config=held_cfg)), True)
    assert held["alt_step_s"] is not None and held["alt_step_s"] > 2.5
    m = metrics(fly(d, "trim"), attached=True)  # the default
    assert not m["flipped"]
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 2.0


def test_an_in_flight_raise_jumps_only_while_the_integral_holds_little() -> None:
    """The integral is stored in deg, so a ki jump scales the torque it holds: near zero
    (a load just arriving) the raise is at once; at the clamp (after a relax) it would be
    a torque step of (1200 / 500 - 1) x 16,650 units, so it is ramped instead."""
    cfg = TrimConfig()
    gains = GainAdapter(cfg)
    gains.boost("pitch", 1200.0, 1000.0, 0.0)  # 1.4 x 1000 units: within the step allowed
    assert gains.axes["pitch"].sent == 1200.0
    wound = GainAdapter(cfg)
    clamp = RATE_KI_DEFAULT * 33.3
    wound.boost("pitch", 1200.0, clamp, 0.0)
    assert wound.axes["pitch"].sent == RATE_KI_DEFAULT  # no jump ...
    assert wound.axes["pitch"].target == 1200.0  # ... but the raise is wanted
    sent = []
    for k in range(1, 11):
        t = 0.1 * k
        wound.step("pitch", clamp, 0.0, t)  # attitude integral with room: no raise of its own
        sent.append(wound.axes["pitch"].sent)
    steps = [b - a for a, b in zip([RATE_KI_DEFAULT, *sent], sent, strict=False)]
    assert sent[-1] > RATE_KI_DEFAULT + 100.0
    assert max(steps) <= cfg.ki_ramp_per_s * 2 * cfg.ki_send_every_s + 0.1
