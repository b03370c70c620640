"""Thrust priority near full motors (mode ``trim``): the commanded tilt fades out as the
busiest motor runs out, and a heavy drone in wind that stalled at 0.13 m now flies its
script (units: motor command units, deg, m, s)."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.config import StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import draw, fly, metrics, scenario
from fogpilot.services.stabilizer.flight import acting_collective
from fogpilot.services.stabilizer.priority import ThrustPriority, motor_margin
from fogpilot.services.stabilizer.simloop import simulate


def est(t: float, thrust: float, motors: tuple[float, float, float, float] | None) -> Estimate:
    return Estimate(
        t=t, roll=0.0, pitch=0.0, yaw=0.0, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=0.0, thrust=thrust, z=0.5, vz=0.0,
        motors=motors,
    )  # fmt: skip


def test_motor_margin_counts_the_excess_the_mixer_took_off() -> None:
    assert motor_margin(est(0.0, 40000.0, (45000.0, 35000.0, 40000.0, 40000.0))) == 20535.0
    # Thrust 60000 asked, the mixer took 10,000 off all four: 10,000 short, not 0.
    clipped = est(0.0, 60000.0, (65535.0, 40000.0, 45000.0, 49465.0))
    assert motor_margin(clipped) == -10000.0
    assert motor_margin(est(0.0, 40000.0, None)) is None  # not logged
    assert motor_margin(est(0.0, 0.0, (0.0, 0.0, 0.0, 0.0))) is None  # motors off


def test_priority_fades_the_tilt_out_as_the_busiest_motor_fills() -> None:
    cfg = TrimConfig()
    priority = ThrustPriority(cfg)
    roomy = (40000.0, 30000.0, 35000.0, 35000.0)
    assert priority.factor(est(0.0, 35000.0, roomy), 0.0) == 1.0
    full = (65535.0, 40000.0, 45000.0, 49465.0)  # 10,000 short
    factors = [priority.factor(est(0.02 * k, 60000.0, full), 0.02 * k) for k in range(1, 60)]
    assert all(b <= a for a, b in zip(factors, factors[1:], strict=False))  # low-passed
    assert factors[0] > 0.5 and factors[-1] == 0.0
    half = 65535.0 - 0.5 * cfg.priority_full_margin
    steady = ThrustPriority(cfg)
    motors = (half, 30000.0, 30000.0, 30000.0)
    assert steady.factor(est(0.0, sum(motors) / 4.0, motors), 0.0) == 0.5  # none clipped
    assert ThrustPriority(cfg).factor(est(0.0, 60000.0, None), 0.0) == 1.0  # no telemetry


def test_trim_keeps_its_own_trim_but_not_the_damping_tilt_at_full_motors() -> None:
    correction = TrimCorrection(StabilizerConfig())
    full = (65535.0, 40000.0, 45000.0, 49465.0)
    out = Attitude(0.0, 0.0, 0.0)
    for k in range(60):
        out = correction.correct(Attitude(4.0, -3.0, 0.0), est(0.02 * k, 60000.0, full),
                                 0.02 * k, True)  # fmt: skip
    assert (out.roll, out.pitch) == correction.trim  # the damping's 4 / -3 deg gone
    roomy = TrimCorrection(StabilizerConfig())
    calm = est(0.0, 35000.0, (36000.0, 34000.0, 35000.0, 35000.0))
    kept = roomy.correct(Attitude(4.0, -3.0, 0.0), calm, 0.0, True)
    assert (kept.roll, kept.pitch) == (4.0, -3.0)


@pytest.mark.slow
def test_heavy_drone_in_wind_flies_its_script_where_stock_does() -> None:
    """Seed 1, run 32 of the evaluation: 10 g at 28 mm (busiest motor at 97.8 % in still
    air), 1.2 m/s wind. Before: trim stalled at 0.13 m (velocity damping against the wind
    and a wound-up yaw integral from the floor kept the busiest motor clipping) and never
    made the heading step; stock flew it. Now both fly it, and trim turns in < 2 s."""
    d = draw(32, 1)
    assert d.feasible and d.wind_ms > 1.0 and 0.97 < d.busiest_motor_fraction < 0.99
    result = {mode: fly(d, mode) for mode in ("off", "trim")}
    trim = metrics(result["trim"])
    assert max(s.z for s in result["trim"].samples) > 0.45
    assert trim["lifted"] and not trim["flipped"]
    assert trim["yaw_step_s"] is not None and trim["yaw_step_s"] < 2.0
    assert metrics(result["off"])["lifted"]
    # Without the priority the old stall comes back: it is what made the difference (the
    # floor yaw unload, which frees the same busiest motor on the floor, off as then).
    without = dataclasses.replace(TrimConfig(), priority_full_margin=0.0, floor_yaw_unload_deg=0.0)
    config = dataclasses.replace(StabilizerConfig(), trim=without)
    stalled = simulate(dataclasses.replace(scenario(d, "trim"), config=config))
    assert max(s.z for s in stalled.samples) < 0.3


def test_hover_observer_sees_the_collective_the_mixer_left() -> None:
    # Clipped: 60000 asked, mean of the motors 50,134: 9,866 went nowhere.
    clipped = est(0.0, 60000.0, (65535.0, 40000.0, 45000.0, 50000.0))
    assert acting_collective(clipped, 60000.0) == pytest.approx(60000.0 - 9866.25)
    # Not clipped, or not logged: the thrust sent (at most the firmware's cap).
    calm = est(0.0, 40000.0, (42000.0, 38000.0, 40000.0, 40000.0))
    assert acting_collective(calm, 41000.0) == 41000.0
    assert acting_collective(est(0.0, 60000.0, None), 62000.0) == 60000.0


@pytest.mark.slow
def test_altitude_step_after_a_load_arrives_in_hover_does_not_overshoot() -> None:
    """Seed 1, run 86: 8 g at 40 mm attached in hover (busiest motor at 97.7 %). The drone
    climbs back with the mixer clipping; fed the thrust sent, the hover observer pinned
    its estimate 20 % high and the step overshot to 0.75 m (2.44 s). Now < 2 s."""
    d = draw(86, 1)
    assert d.attach and d.feasible and d.alt_step_min_s < 2.0
    run = fly(d, "trim")
    m = metrics(run, attached=True)
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 2.0
    assert max(s.z for s in run.samples) < 0.74


def test_a_brakes_thrust_cut_is_not_margin_for_tilt() -> None:
    """Braking at the end of a climb the altitude loop cut the thrust to 41,750 units: the
    busiest motor then reads 7,535 units of margin, but at the 50,000-unit hover it goes
    back to it is 715 short. With ``priority_hover_margin`` the priority takes the
    smaller, so the tilt stays off; with the momentary margin alone it is handed back."""
    braking = (58000.0, 37000.0, 30000.0, 42000.0)  # M1 16,250 above the mean of 41,750
    at_cut = est(0.0, 41750.0, braking)
    assert motor_margin(at_cut) == pytest.approx(7535.0)
    hover = 50000.0
    on, off = TrimConfig(), dataclasses.replace(TrimConfig(), priority_hover_margin=False)
    assert ThrustPriority(on).factor(at_cut, 0.0, hover) == 0.0
    assert ThrustPriority(off).factor(at_cut, 0.0, hover) == 1.0
    assert ThrustPriority(on).factor(at_cut, 0.0) == 1.0  # without an estimate: momentary
    # A light drone with room at its hover keeps its tilt either way.
    light = est(0.0, 30000.0, (33000.0, 29000.0, 28000.0, 30000.0))
    assert ThrustPriority(on).factor(light, 0.0, 30000.0) == 1.0
