"""Altitude hold when the weight changes (mode-independent flight logic): a load attached
in hover is caught from the speed's slope within a few ticks, the hover estimate does not
wind up while the collective is at its limit, and an ``up`` during a take-off raises the
height it climbs to (units: m, s, thrust units)."""

from __future__ import annotations

import dataclasses
import random

import pytest

from fogpilot.services.stabilizer.config import THRUST_CAP, FlightConfig
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import ATTACH_AT_S, UP_AT_S, draw, fly, metrics
from fogpilot.services.stabilizer.flight import FlightLogic, acting_collective
from fogpilot.services.stabilizer.hover import GRAVITY_MS2, HoverObserver
from fogtest.estimates import level

OLD, NEW = 36500.0, 47300.0  # 27 g, then 8 g more: the weight in thrust units


def est(t: float, z: float = 0.5, vz: float = 0.0, thrust: float = 40000.0) -> Estimate:
    return level(t, z, vz, thrust)


def learnt_after(seconds: float, catching: bool, noise_ms: float = 0.0) -> tuple[float, int]:
    """Fraction of a 27 g -> 35 g weight step learnt ``seconds`` after it, the altitude
    loop's speed damping acting on the thrust, the speed measured with white noise; and
    the number of catches."""
    cfg = FlightConfig()
    obs = HoverObserver(cfg.hover_observer_rad_s, catch_ms2=cfg.load_catch_ms2, catch_window_s=0.06)
    rng = random.Random(5)
    hover, vz, dt, sent = OLD, 0.0, 0.02, []
    for k in range(int(seconds / dt) + 1):
        t = k * dt
        thrust = hover - cfg.z_kd * vz
        sent.append(thrust)
        obs.sent(t, thrust, 1.0)
        acting = sent[max(0, k - 2)]  # link and motor lag
        vz += GRAVITY_MS2 * (acting / NEW - 1.0) * dt
        hover = obs.update(t, vz + rng.gauss(0.0, noise_ms), hover, dt, catching)
    return (hover - OLD) / (NEW - OLD), obs.catches


def test_a_load_attached_in_hover_is_caught_within_a_tenth_of_a_second() -> None:
    """Holding, the weight step is taken from the speed's slope: 80 % of it is learnt
    0.1 s after (the slow observer alone: under 15 %), with the speed's noise on."""
    caught, catches = learnt_after(0.1, catching=True, noise_ms=0.005)
    slow, none = learnt_after(0.1, catching=False, noise_ms=0.005)
    assert caught > 0.8 and catches >= 1
    assert slow < 0.15 and none == 0
    settled, _ = learnt_after(1.0, catching=True, noise_ms=0.005)
    assert settled == pytest.approx(1.0, abs=0.05)  # no overshoot left behind


def test_the_speeds_noise_in_a_steady_hover_catches_nothing() -> None:
    """10 s of hover at the true weight, the speed measured with 1 cm/s of white noise
    (the sim's estimate noise; the fog's filter leaves less): not one catch."""
    cfg = FlightConfig()
    obs = HoverObserver(cfg.hover_observer_rad_s, catch_ms2=cfg.load_catch_ms2)
    rng = random.Random(11)
    hover = OLD
    for k in range(500):
        t = 0.02 * k
        obs.sent(t, OLD, 1.0)
        hover = obs.update(t, rng.gauss(0.0, 0.01), hover, 0.02, True)
    assert obs.catches == 0
    assert hover == pytest.approx(OLD, rel=0.02)


def test_catch_only_while_holding_a_height() -> None:
    flight = FlightLogic(FlightConfig())
    flight.state, flight.z_goal, flight.z_target = "flying", 0.5, 0.5
    flight.yaw_goal = flight.yaw_target = 0.0
    t = 0.0
    for _ in range(30):
        flight.command(est(t), t)
        t += 0.02
    assert flight.holding(t)
    assert flight.gesture("up")
    flight.command(est(t), t)  # the target starts to move
    assert not flight.holding(t)


def test_no_hover_estimate_wind_up_while_the_thrust_is_at_its_cap() -> None:
    """Below the target with the thrust at the firmware's cap: the hover estimate (the
    altitude integrator) stays; with room left it integrates the error as before."""
    cfg = FlightConfig(hover_observer_rad_s=0.0)  # the integrator alone
    results = {}
    for thrust in (float(THRUST_CAP), 40000.0):
        flight = FlightLogic(cfg)
        flight.state, flight.z_goal, flight.z_target = "flying", 0.5, 0.5
        flight.yaw_goal = flight.yaw_target = 0.0
        start = flight.hover_thrust
        for k in range(50):
            flight.command(est(0.02 * k, z=0.3, thrust=thrust), 0.02 * k)
        results[thrust] = flight.hover_thrust - start
    assert results[float(THRUST_CAP)] == 0.0
    assert results[40000.0] > 2000.0


def test_strokes_during_a_take_off_are_not_lost() -> None:
    flight = FlightLogic(FlightConfig())
    flight.state = "armed"
    flight.zero_thrust_sent = 1
    assert flight.control("takeoff", est(0.0, z=0.0), 0.5)
    assert flight.begin_takeoff_if_ready(est(0.0, z=0.0))
    assert flight.gesture("up") and flight.z_goal == pytest.approx(0.7)
    assert flight.gesture("left")  # a heading step is kept from the heading at the stroke
    flight.command(est(0.02, z=0.0), 0.02)
    assert flight.yaw_goal == pytest.approx(30.0)
    assert flight.yaw_target == pytest.approx(0.0)  # ... but waits until off the floor ...
    flight.command(est(0.04, z=0.2), 0.04)
    assert flight.yaw_target is not None and flight.yaw_target > 0.0  # ... then turns
    for _ in range(3):
        assert flight.gesture("down")
    assert flight.z_goal == pytest.approx(FlightConfig().min_height_m)  # 0.1 m: clamped
    assert not flight.gesture("down")


@pytest.mark.slow
def test_load_attached_in_hover_sags_less_and_climbs_the_step_sooner() -> None:
    """Seed 1, run 8: 8 g at 40 mm attached at 3 s, busiest motor at 98.9 %. Before, the
    slow observer let the drone sink at 0.29 m/s to 0.20 m, the integrator wound the
    hover estimate to 53,800 (the load: ~47,000) and the step took 3.5 s; caught, it
    bottoms out above 0.30 m and the step takes ~2.0 s (its bound from rest: 1.8 s)."""
    d = draw(8, 1)
    assert d.attach and d.feasible and d.busiest_motor_fraction > 0.98
    run = fly(d, "trim")
    m = metrics(run, attached=True)
    assert not m["flipped"]
    lowest = min(s.z for s in run.samples if ATTACH_AT_S <= s.t < UP_AT_S)
    assert lowest > 0.3
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 2.5


@pytest.mark.slow
def test_up_during_a_slow_heavy_take_off_is_not_lost() -> None:
    """Seed 1, run 32: 10 g at 27 mm in 1.2 m/s of wind, pinned on the floor at full
    motors until 3.8 s, still taking off when the ``up`` comes at 5 s. The stroke used to
    be dropped (the drone hovered at 0.5 m, the step never reached); now the take-off
    climbs to 0.7 m."""
    d = draw(32, 1)
    run = fly(d, "trim")
    m = metrics(run)
    assert not m["flipped"] and not m["flying_at_up"]
    assert m["alt_step_s"] is not None and m["alt_step_s"] < 3.5


def brake_of_a_clipped_climb(from_offset: bool) -> tuple[float, int]:
    """A climb clipped by the mixer (60,000 sent, the busiest motor 20,000 over the mean:
    the mixer leaves 45,535 for a weight of 45,000) whose thrust the altitude loop then
    cuts 6,000 units a tick to 38,000 and brings back to the weight, holding (a catch
    armed) all along. The plant is the firmware's mixer on the setpoint of two ticks ago;
    the telemetry shows the previous setpoint's thrust and motors. No speed noise: the
    sim's seed 7 run 97 (offset ~15,500) needed its noise on top to reach the catch; a
    larger offset reaches it alone. Returns the hover estimate and its catches."""
    weight, offset, dt = 45000.0, 20000.0, 0.02
    torque = (offset, -offset / 3.0, -offset / 3.0, -offset / 3.0)  # busiest +20,000

    def motors(thrust: float) -> tuple[float, float, float, float]:
        excess = max(0.0, thrust + offset - 65535.0)
        m = [thrust + d - excess for d in torque]
        return m[0], m[1], m[2], m[3]

    schedule = [60000.0] * 15
    while schedule[-1] > 38000.0:
        schedule.append(max(38000.0, schedule[-1] - 6000.0))
    while schedule[-1] < weight:
        schedule.append(min(weight, schedule[-1] + 2000.0))
    schedule += [weight] * 10
    obs = HoverObserver(3.0, catch_ms2=FlightConfig().load_catch_ms2, catch_window_s=0.06)
    hover, vz, sent = weight, 0.0, [schedule[0]] * 2
    for k, thrust in enumerate(schedule):
        t = k * dt
        fw = sent[-1]  # the telemetry: the setpoint before this one
        telemetry = est(t, vz=vz, thrust=fw)
        telemetry = dataclasses.replace(telemetry, motors=motors(fw))
        obs.sent(t, acting_collective(telemetry, thrust, from_offset), 1.0)
        sent.append(thrust)
        acting = sum(motors(sent[-3])) / 4.0  # link and motor lag: two ticks
        vz += GRAVITY_MS2 * (acting / weight - 1.0) * dt
        hover = obs.update(t, vz, hover, dt, True)
    return hover, obs.catches


def test_the_brake_of_a_clipped_climb_is_not_taken_for_a_lighter_load() -> None:
    """The mixer's clipping of each thrust follows from the busiest motor's offset: with
    the last telemetry's excess (the previous setpoint's) taken off thrusts the mixer no
    longer clips, the brake looked like a lighter load and was caught as one."""
    hover, catches = brake_of_a_clipped_climb(from_offset=True)
    assert catches == 0
    assert hover == pytest.approx(45000.0, rel=0.02)
    old_hover, old_catches = brake_of_a_clipped_climb(from_offset=False)
    assert old_catches >= 1 and old_hover < 0.95 * 45000.0  # the bug, reproduced


def test_the_acting_collective_is_this_thrusts_clipping() -> None:
    """Telemetry of a clipped setpoint (60,000 sent, the busiest motor 15,535 over the
    mean, 10,000 taken off): a lower thrust is clipped less, or not at all."""
    clipped = dataclasses.replace(
        est(0.0, thrust=60000.0), motors=(65535.0, 44822.0, 44822.0, 44821.0)
    )
    assert acting_collective(clipped, 60000.0) == pytest.approx(50000.0, abs=1.0)
    assert acting_collective(clipped, 52000.0) == pytest.approx(50000.0, abs=1.0)
    assert acting_collective(clipped, 45000.0) == 45000.0
    assert acting_collective(clipped, 45000.0, from_offset=False) == pytest.approx(35000.0, abs=1.0)
