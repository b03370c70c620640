"""A touchdown while flying goes back through the take-off spool-up (mode ``trim``):
a load attached in hover that sank the drone to the floor no longer leaves it pinned
there with the onboard integrators winding up (units: m, s, deg)."""

from __future__ import annotations

import dataclasses

import pytest

from fogpilot.services.stabilizer.config import FlightConfig
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import (
    LEFT_AT_S,
    UP_AT_S,
    Draw,
    draw,
    fly,
    metrics,
    scenario,
)
from fogpilot.services.stabilizer.flight import FlightLogic
from fogpilot.services.stabilizer.simloop import Run, simulate
from fogtest.estimates import level


def est(t: float, z: float, vz: float = 0.0, yaw: float = 0.0) -> Estimate:
    return level(t, z, vz, yaw=yaw)


def flying(z_goal: float = 0.5) -> FlightLogic:
    flight = FlightLogic(FlightConfig())
    flight.state, flight.z_goal, flight.z_target = "flying", z_goal, z_goal
    flight.yaw_goal = flight.yaw_target = 0.0
    return flight


def test_touchdown_is_resting_low_for_a_while_and_keeps_the_goal() -> None:
    cfg = FlightConfig()
    flight = flying(0.7)
    # Sinking through the floor height is not resting yet; a short rest is not either.
    assert not flight.touched_down(est(0.0, 0.02, vz=-0.2), 0.0)
    assert not flight.touched_down(est(0.1, 0.009), 0.1)
    assert not flight.touched_down(est(0.1 + 0.5 * cfg.touchdown_s, 0.009), 0.25)
    assert flight.state == "flying"
    assert flight.touched_down(est(0.1 + cfg.touchdown_s, 0.009), 0.1 + cfg.touchdown_s)
    assert flight.state == "takeoff" and flight.z_goal == 0.7 and flight.z_target == 0.009
    # High up, or landing, never.
    assert not flying().touched_down(est(1.0, 0.3), 1.0)
    landing = flying()
    landing.state = "landing"
    assert not landing.touched_down(est(0.0, 0.009), 0.0)
    assert not landing.touched_down(est(1.0, 0.009), 1.0)


def test_heading_step_asked_on_the_floor_is_turned_once_off_it() -> None:
    flight = flying()
    step = flight.config.heading_step_deg
    t = 0.0
    while not flight.touched_down(est(t, 0.009, yaw=5.0), t):
        t += 0.02
    for _ in range(10):  # on the floor: the goal is the heading
        t += 0.02
        flight.command(est(t, 0.009, yaw=5.0), t)
    assert flight.yaw_goal == pytest.approx(5.0, abs=0.5)
    assert flight.gesture("left")  # re-taking off: gestures still count, from the heading
    for _ in range(10):  # the floor swings it: the target follows ...
        t += 0.02
        flight.command(est(t, 0.009, yaw=3.0), t)
    assert flight.yaw_target == pytest.approx(3.0, abs=0.5)
    assert flight.yaw_goal == pytest.approx(5.0 + step, abs=0.5)  # ... the goal stays
    t += 0.02
    flight.command(est(t, 0.2, yaw=3.0), t)  # off the floor: turning toward it
    assert flight.yaw_goal == pytest.approx(5.0 + step, abs=0.5)
    assert flight.yaw_target is not None and flight.yaw_target > 3.0


def test_a_turn_that_sags_the_drone_is_not_handed_back_to_the_floor() -> None:
    """Taking off, the heading is the fog's once the drone is ``floor_heading_height_m``
    up; a sag under it (a turn near full motors costs collective) keeps the turn going,
    only the spool-up finding the drone back on its feet hands the heading to the floor."""
    flight = flying()
    t = 0.0
    while not flight.touched_down(est(t, 0.009), t):
        t += 0.02
    assert flight.gesture("left")
    high = flight.config.floor_heading_height_m
    for z in (0.009, 0.009, high - 0.005, high + 0.002, high + 0.002):  # rising slowly
        t += 0.02
        flight.command(est(t, z), t)
    assert flight.yaw_target is not None and flight.yaw_target > 0.0  # turning
    t += 0.02
    flight.command(est(t, high - 0.01, yaw=1.0), t)  # the sag
    turning = flight.yaw_target
    t += 0.02
    flight.command(est(t, high - 0.01, yaw=1.2), t)
    assert flight.yaw_target > turning  # the profile goes on, not the measured heading
    flight.back_on_floor()
    for _ in range(10):
        t += 0.02
        flight.command(est(t, 0.009, yaw=1.2), t)
    assert flight.yaw_target == pytest.approx(1.2, abs=0.5)  # the floor's heading again
    assert flight.yaw_goal == pytest.approx(flight.config.heading_step_deg, abs=0.5)


def fly_without_load_catch(d: Draw) -> Run:
    """Fly ``d`` in trim with the load catch off (the slow observer alone): the catch
    keeps these drones off the floor, so their touchdown is reproduced without it -- and
    without the relief lean while climbing (``relief_when_climbing``), which without a
    catch now keeps them off the floor too (it leans them as a catch would)."""
    sc = scenario(d, "trim")
    flight = dataclasses.replace(sc.config.flight, load_catch_ms2=0.0)
    trim = dataclasses.replace(sc.config.trim, relief_when_climbing=False)
    config = dataclasses.replace(sc.config, flight=flight, trim=trim)
    return simulate(dataclasses.replace(sc, config=config))


@pytest.mark.slow
def test_load_that_sank_the_drone_to_the_floor_lifts_again_and_turns() -> None:
    """Seed 7, run 99: 8 g at 40 mm attached in hover, busiest motor at 99.6 %. The sag
    took the drone to the floor; flying on its feet, the trim and the onboard integrators
    wound up (rate integrals past 30,000 units), the mixer clipped and it never lifted
    again: no heading step. Now it spools up again, lifts and turns in < 2 s.

    The load catch (``hover``) now keeps this drone off the floor and it turns in < 2 s
    (checked last), so the touchdown is reproduced with the catch off (the slow observer
    alone, as when it sank). There the turn now takes ~2.4 s: the hover estimate no longer
    winds up to its clamp while the drone sinks at full motors, so the re-spool starts
    from the weight (75 %) instead of from the wound-up estimate and lifts ~0.4 s later."""
    d = draw(99, 7)
    assert d.attach and d.feasible and d.busiest_motor_fraction > 0.99
    run = fly_without_load_catch(d)
    m = metrics(run, attached=True)
    assert not m["flipped"]
    floor = [s for s in run.samples if UP_AT_S <= s.t < LEFT_AT_S and s.on_ground]
    assert floor and any(s.flight == "takeoff" for s in floor)  # it did touch down
    assert m["yaw_step_s"] is not None and m["yaw_step_s"] < 2.5
    assert max(s.z for s in run.samples if s.t > LEFT_AT_S) > 0.05  # off the floor again
    caught = fly(d, "trim")  # the default: the load caught, no touchdown, the turn made
    assert not any(s.on_ground for s in caught.samples if UP_AT_S <= s.t < LEFT_AT_S)
    turned = metrics(caught, attached=True)["yaw_step_s"]
    assert turned is not None and turned < 2.0


@pytest.mark.slow
def test_heading_step_asked_during_a_slow_relift_is_turned_in_time() -> None:
    """Seed 1, run 34: 8 g at 40 mm attached in hover, busiest motor at 99.6 % (the best
    climb 0.04 m/s^2). It touched down, and the ``left`` came while it was re-taking off
    on its feet. It rose so slowly that waiting for 5 cm before turning, and handing the
    turn back to the floor when the turn's own sag took it under 5 cm, made the step
    2.27 s; the bang-bang bound is 1.71 s.

    The load catch now keeps this drone off the floor (it turns in 0.86 s), so the
    touchdown is reproduced with the catch off, as in the test above."""
    d = draw(34, 1)
    assert d.attach and d.feasible and d.yaw_step_min_s < 2.0
    run = fly_without_load_catch(d)
    m = metrics(run, attached=True)
    assert not m["flipped"]
    at_left = next(s for s in run.samples if s.t >= LEFT_AT_S)
    assert at_left.flight == "takeoff" and at_left.z < 0.03  # asked on the floor
    assert m["yaw_step_s"] is not None and m["yaw_step_s"] < 2.0
