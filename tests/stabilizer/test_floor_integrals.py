"""While the floor holds the frame during a take-off, the fog keeps the firmware's
integrators from winding past what the drone will need once airborne (mode ``trim``):
the attitude integrals' share of the rate demand is cancelled, and the yaw target sits
behind the heading by the yaw the firmware still pushes (units: deg, command units, s)."""

from __future__ import annotations

import dataclasses
import itertools

import pytest

from fogpilot.services.stabilizer.config import (
    ATT_KP,
    FlightConfig,
    StabilizerConfig,
    TrimConfig,
)
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection, floor_attitude
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.evalsuite import UP_AT_S, draw, metrics, scenario
from fogpilot.services.stabilizer.flight import FlightLogic
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.services.stabilizer.priority import motor_yaw
from fogpilot.services.stabilizer.simloop import Event, Run, Scenario, simulate
from fogpilot.sim.firmware import mix


def est(t: float, z: float = 0.01, yaw: float = 0.0, **kw: object) -> Estimate:
    base = Estimate(
        t=t, roll=0.0, pitch=0.0, yaw=yaw, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=0.0, pitch_raw=0.0, yaw_raw=yaw, thrust=50000.0, z=z, vz=0.0,
    )  # fmt: skip
    return dataclasses.replace(base, **kw)  # type: ignore[arg-type]


def test_motor_yaw_reads_the_mixers_yaw_term_through_its_clipping() -> None:
    # The firmware's own mixer, busiest motor over full thrust (the excess comes off all).
    motors = mix(60000.0, -7000.0, 24000.0, 1000.0)
    assert max(motors) == 65535 and sum(motors) / 4.0 < 60000.0
    assert motor_yaw(est(0.0, motors=tuple(float(m) for m in motors))) == pytest.approx(
        1000.0, abs=1.0
    )
    # A motor clipped at zero loses its share: no reading rather than a wrong one.
    clipped = tuple(float(m) for m in mix(20000.0, 0.0, 50000.0, 0.0))
    assert min(clipped) == 0.0 and motor_yaw(est(0.0, motors=clipped)) is None
    assert motor_yaw(est(0.0)) is None  # no motor telemetry


UNLOAD = TrimConfig()  # the default: the floor yaw unload on


def taking_off(mode: str = "trim") -> FlightLogic:
    flight = FlightLogic(FlightConfig())
    if mode == "trim":  # as the Stabilizer wires it
        flight.floor_yaw_offset = TrimCorrection(StabilizerConfig(trim=UNLOAD)).floor_yaw_offset
    flight.control("arm", est(0.0), None)
    flight.zero_thrust_sent = 1
    flight.control("takeoff", est(0.0), 0.5)
    assert flight.begin_takeoff_if_ready(est(0.0))
    return flight


def test_floor_yaw_target_sits_behind_the_heading_by_the_wound_yaw() -> None:
    """On the floor a yaw command of +1,000 units is the firmware's rate integral, wound
    up resisting the floor spin (the floor holds the heading): the target drops behind the
    heading so the firmware's yaw loop pulls it back toward zero; off the floor the heading
    is the flight's again and the offset goes."""
    cfg = UNLOAD
    assert cfg.floor_yaw_unload_deg > 0.0
    wound = tuple(float(m) for m in mix(50000.0, -7000.0, 22000.0, 1000.0))
    # Onboard-only (mode off): the target tracks the heading, as it always did.
    plain = taking_off("off")
    for k in range(1, 30):
        plain.command(est(0.02 * k, yaw=10.0, motors=wound), 0.02 * k)
    assert plain.yaw_target == pytest.approx(10.0, abs=1e-6)
    # Each reading held 2 s: the unload is low-passed over ``floor_yaw_unload_lpf_s``.
    ticks = int(round((2.0 + 6.0 * cfg.floor_yaw_unload_lpf_s) / 0.02))
    flight = taking_off()
    for k in range(1, ticks):
        flight.command(est(0.02 * k, yaw=10.0, motors=wound), 0.02 * k)
    assert flight.yaw_target == pytest.approx(10.0 - cfg.floor_yaw_unload_deg, abs=0.3)
    # The floor owns the goal too, but the goal is the heading: the unload is the
    # firmware's business on the floor and must not turn the drone once it is off it.
    assert flight.yaw_goal == pytest.approx(10.0, abs=1e-6)
    # Far more yaw than that: the offset stays within its bound.
    hard = tuple(float(m) for m in mix(45000.0, 0.0, 0.0, 5000.0))
    for k in range(ticks, 2 * ticks):
        flight.command(est(0.02 * k, yaw=10.0, motors=hard), 0.02 * k)
    assert flight.yaw_target == pytest.approx(10.0 - cfg.floor_yaw_unload_max_deg, abs=0.3)
    # Negative yaw: the target leads the heading instead.
    back = tuple(float(m) for m in mix(50000.0, 0.0, 0.0, -500.0))
    for k in range(2 * ticks, 3 * ticks):
        flight.command(est(0.02 * k, yaw=10.0, motors=back), 0.02 * k)
    assert flight.yaw_target == pytest.approx(10.0 + 0.5 * cfg.floor_yaw_unload_deg, abs=0.3)
    # Off the floor (3 cm): no more offset; the target goes back to the heading through
    # the profile (no jump), from the drone's own yaw rate.
    before, t = flight.yaw_target, 0.02 * 3 * ticks
    flight.command(est(t, z=0.2, yaw=10.0, motors=wound), t)  # the next 20 ms tick
    assert abs(flight.yaw_target - before) < 1.0
    for k in range(1, 100):
        flight.command(est(t + 0.02 * k, z=0.2, yaw=10.0, motors=wound), t + 0.02 * k)
    assert flight.yaw_target == pytest.approx(10.0, abs=0.2)


def floor_yaw_terms(lpf_s: float, seed: int) -> list[float]:
    """The motors' yaw term (units) at every telemetry while a bare drone in still air
    stands on its feet spooling up, with the floor unload low-passed over ``lpf_s``."""
    samples: list[float] = []

    def watch(t: float, stab: Stabilizer) -> None:
        e = stab.estimate
        yaw = motor_yaw(e) if e is not None else None
        if stab.flight.state == "takeoff" and e is not None and yaw is not None:
            if (e.z or 0.0) < 0.02 and t > 0.3:
                samples.append(yaw)

    config = StabilizerConfig(trim=dataclasses.replace(UNLOAD, floor_yaw_unload_lpf_s=lpf_s))
    takeoff = (Event(0.0, action="arm"), Event(0.2, action="takeoff", height=0.5))
    simulate(Scenario(config, takeoff, 2.0, seed=seed), observer=watch)
    assert len(samples) >= 20
    return samples


@pytest.mark.parametrize("seed", [0, 3])
def test_a_low_passed_floor_yaw_unload_does_not_ring(seed: int) -> None:
    """The unload reads the firmware's yaw term off the motors and moves the target,
    which the firmware's yaw kp turns back into 720 units per deg: a loop of gain ~5.8
    through ~40 ms of link, telemetry and tick. Taken at once (``floor_yaw_unload_lpf_s``
    0, the default) it rings at the floor target's rate limit: the yaw term swings
    +-1,750 units with an 80 ms period (steps of up to 970 units between 10 ms samples);
    low-passed over 0.3 s it stays within a few hundred."""
    ringing = floor_yaw_terms(0.0, seed)
    assert max(abs(y) for y in ringing) > 1200.0
    assert max(abs(b - a) for a, b in itertools.pairwise(ringing)) > 600.0
    damped = floor_yaw_terms(0.3, seed)
    assert max(abs(y) for y in damped) < 400.0
    assert max(abs(b - a) for a, b in itertools.pairwise(damped)) < 250.0


def test_no_floor_yaw_offset_in_a_relift_after_a_touchdown() -> None:
    """A load that sank the drone to the floor leaves it ~1 % of lift: it hovers a few mm
    up in its relift, where the offset would turn it (and a turn sags it back)."""
    wound = tuple(float(m) for m in mix(50000.0, -7000.0, 22000.0, 1000.0))
    flight = taking_off()
    flight.state, flight.z_goal, flight.z_target = "flying", 0.5, 0.5
    flight.yaw_goal = flight.yaw_target = 10.0
    t = 0.0
    while not flight.touched_down(est(t, z=0.01, yaw=10.0), t):
        t += 0.02
        assert t < 1.0
    for k in range(1, 30):
        flight.command(est(t + 0.02 * k, yaw=10.0, motors=wound), t + 0.02 * k)
    assert flight.state == "takeoff" and flight.yaw_target == pytest.approx(10.0, abs=1e-6)


def spooling() -> TrimCorrection:
    corr = TrimCorrection(StabilizerConfig(trim=TrimConfig(floor_att_cancel=True)))
    corr.on_takeoff(0.0)
    assert corr.takeoff_thrust(est(0.0), 0.0, 36500.0) is not None
    assert corr.spool.active
    return corr


def test_spooling_on_the_floor_cancels_the_attitude_integrals_share() -> None:
    """The firmware's rate demand is ATT_KP x (setpoint - angle) + attitude integral; the
    floor-held frame cannot turn, so that integral's share only winds the rate integral
    past the load's torque (measured: its 3.4 deg/s after the pivot wound the pitch rate
    integral 2,700 units past the airborne need). The setpoint cancels it: the rate demand
    is the pivot tilt's alone."""
    corr = spooling()
    wound = est(0.1, att_roll_outi=-1.2, att_pitch_outi=3.4, pitch=0.4)
    assert floor_attitude(wound) == (pytest.approx(1.2 / ATT_KP), pytest.approx(-3.4 / ATT_KP))
    out = corr.correct(Attitude(2.0, -3.0, 5.0), wound, 0.1, True, taking_off=True)
    assert (out.roll, out.pitch) == floor_attitude(wound)
    assert out.yaw_target == 5.0
    # What the firmware then asks of its rate loop: the tilt's part only.
    demand = ATT_KP * (out.pitch - wound.pitch) + (wound.att_pitch_outi or 0.0)
    assert demand == pytest.approx(-ATT_KP * wound.pitch)
    # Off the floor the spool no longer holds it: the command passes as before.
    corr.spool.state = "clearing"
    off = corr.correct(Attitude(2.0, -3.0, 5.0), dataclasses.replace(wound, t=0.12), 0.12, True)
    assert (off.roll, off.pitch) == (pytest.approx(2.0), pytest.approx(-3.0))
    # Switched off: the floor setpoint is the command's (level on the floor).
    cfg = StabilizerConfig(trim=TrimConfig(floor_att_cancel=False))
    plain = TrimCorrection(cfg)
    plain.on_takeoff(0.0)
    plain.takeoff_thrust(est(0.0), 0.0, 36500.0)
    kept = plain.correct(Attitude(0.0, 0.0, 0.0), wound, 0.1, True, taking_off=True)
    assert (kept.roll, kept.pitch) == (0.0, 0.0)


def fly_with(seed: int, index: int, **trim: float) -> Run:
    sc = scenario(draw(index, seed), "trim")
    cfg = dataclasses.replace(sc.config.trim, **trim)  # type: ignore[arg-type]
    return simulate(dataclasses.replace(sc, config=dataclasses.replace(sc.config, trim=cfg)))


@pytest.mark.slow
def test_heavy_take_off_in_wind_leaves_the_floor_in_time_for_the_step() -> None:
    """Seed 1, run 97: 10 g at 27 mm, 1.2 m/s wind, busiest motor at 97.9 % in still-air
    hover. The floor spin wound the firmware's yaw rate integral up, which the mixer adds
    to the busiest motor: with the thrust at its cap the drone sat on the floor and reached
    the +0.2 m step in 2.8 s. With the floor yaw target behind the heading it is off the
    floor earlier and the step is met in < 2 s."""
    d = draw(97, 1)
    assert d.feasible and d.busiest_motor_fraction > 0.97 and d.wind_ms > 1.0
    unloaded = fly_with(1, 97, floor_yaw_unload_deg=UNLOAD.floor_yaw_unload_deg)
    held = fly_with(1, 97, floor_yaw_unload_deg=0.0)

    def clear(run: Run) -> float:
        return next(s.t for s in run.samples if s.z > 0.03)

    assert clear(unloaded) < clear(held) - 0.3
    step, late = metrics(unloaded)["alt_step_s"], metrics(held)["alt_step_s"]
    assert step is not None and step < 2.0 and (late is None or late > step)
    assert not metrics(unloaded)["flipped"]
    # and the drone was off the floor before the step was asked
    assert clear(unloaded) < UP_AT_S


def test_a_spool_pinned_at_the_thrust_cap_cancels_the_attitude_integrals_share() -> None:
    """By default the floor setpoint is the command's while the spool ramps; once the ramp
    has reached the thrust cap without lifting the drone (pinned on its feet), the wound
    attitude integral's share of the rate demand is cancelled, until the spool ends."""
    corr = TrimCorrection(StabilizerConfig())
    assert not corr.config.trim.floor_att_cancel and corr.config.trim.floor_att_cancel_pinned
    corr.on_takeoff(0.0)
    wound = est(0.0, att_roll_outi=-3.6, att_pitch_outi=1.1)
    t = 0.0
    corr.takeoff_thrust(wound, t, 36500.0)
    while corr.spool.thrust < corr.spool.max_thrust:
        assert corr.spool.active and not corr.spool.pinned
        below = corr.correct(Attitude(0.0, 0.0, 0.0), wound, t, True, taking_off=True)
        assert (below.roll, below.pitch) == (0.0, 0.0)
        t += 0.02
        assert t < 3.0, "the level ramp should reach the cap in ~1.3 s"
        wound = dataclasses.replace(wound, t=t)
        corr.takeoff_thrust(wound, t, 36500.0)
    assert corr.spool.pinned
    out = corr.correct(Attitude(0.0, 0.0, 0.0), wound, t, True, taking_off=True)
    assert (out.roll, out.pitch) == floor_attitude(wound)
    assert out.roll == pytest.approx(3.6 / ATT_KP)
    # Capped stays pinned while the floor holds it, even if a pivot backs the ramp off.
    t += 0.02
    corr.takeoff_thrust(dataclasses.replace(wound, t=t, roll=3.0), t, 36500.0)
    assert corr.spool.thrust < corr.spool.max_thrust and corr.spool.pinned
    # Off the floor it is the command again; a new take-off starts unpinned.
    corr.spool.state = "clearing"
    off = corr.correct(
        Attitude(1.0, 0.0, 0.0), dataclasses.replace(wound, t=t + 0.02), t + 0.02, True
    )
    assert off.roll == pytest.approx(1.0)
    corr.on_ground(t + 0.04)
    corr.on_takeoff(t + 0.06)
    corr.takeoff_thrust(dataclasses.replace(wound, t=t + 0.06), t + 0.06, 36500.0)
    assert corr.spool.active and not corr.spool.pinned
    # Switched off: the pinned spool keeps the command's setpoint.
    plain = TrimCorrection(StabilizerConfig(trim=TrimConfig(floor_att_cancel_pinned=False)))
    plain.on_takeoff(0.0)
    plain.takeoff_thrust(wound, 0.0, 36500.0)
    plain.spool.capped = True
    kept = plain.correct(Attitude(0.0, 0.0, 0.0), wound, 0.02, True, taking_off=True)
    assert (kept.roll, kept.pitch) == (0.0, 0.0)


@pytest.mark.slow
def test_a_heavy_take_off_pinned_at_the_cap_leaves_the_floor_and_turns() -> None:
    """Seed 26 run 97: 10 g at 30 mm, 0.8 m/s wind, busiest motor at 99.5 % in a still-air
    hover. The spool reached the 60,000 cap on the floor with the pivot's attitude integral
    (-3.6 deg/s) still asking for a roll the pinned frame cannot make: the rate integral
    wound to -65,000, the mixer took it out of the collective and the take-off was aborted
    after 8 s (both steps missed; off mode reached the heading step). Cancelling that share
    once pinned, the drone leaves the floor, flies before the heading step and meets it."""
    d = draw(97, 26)
    assert d.feasible and d.firmware_holdable and d.busiest_motor_fraction > 0.99
    # The defect as it was (session 12's ``onboard_drift_comp`` off too: the drone slides
    # on the floor at 0.1-0.2 m/s here, and the setpoint's 0.2-0.4 deg drift share alone
    # then frees it, which would hide what this test pins).
    held = fly_with(26, 97, floor_att_cancel_pinned=False, onboard_drift_comp=False)
    assert max(s.z for s in held.samples) < 0.05  # the defect: never off the floor
    run = fly_with(26, 97)
    m = metrics(run)
    assert m["flying_at_left"] and not m["flipped"]
    assert m["yaw_step_s"] is not None and m["yaw_step_s"] < 2.0
