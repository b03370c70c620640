"""Spool-up on the floor, the hover-thrust observer, the asymmetric altitude profile and the
heading on the floor (units: thrust in command units, deg, m, s)."""

from __future__ import annotations

import dataclasses

from fogpilot.services.stabilizer.config import FlightConfig, StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.estimate import Estimate
from fogpilot.services.stabilizer.flight import GRAVITY_MS2, FlightLogic, profile
from fogpilot.services.stabilizer.hover import HoverObserver
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.services.stabilizer.takeoff import SpoolUp

from .test_units import ctl, tel


def est(t: float, roll: float = 0.0, pitch: float = 0.0, z: float = 0.01, vz: float = 0.0,
        yaw: float = 0.0) -> Estimate:  # fmt: skip
    return Estimate(
        t=t, roll=roll, pitch=pitch, yaw=yaw, roll_rate=0.0, pitch_rate=0.0, yaw_rate=0.0,
        roll_raw=roll, pitch_raw=pitch, yaw_raw=yaw, thrust=0.0, z=z, vz=vz,
    )  # fmt: skip


def test_spool_is_fast_to_its_base_then_paced_by_the_pivot_tilt() -> None:
    cfg = TrimConfig()
    spool = SpoolUp(cfg, 60000.0)
    spool.start(est(0.0), 36500.0, 0.0)
    t, out = 0.0, None
    while spool.thrust < spool.base:
        t += 0.02
        out = spool.step(est(t), t, 150000.0)
    assert out is not None and out.state == "spooling"
    assert spool.base == cfg.spool_fraction * 36500.0 and t < 0.25  # 27,375 at 150,000/s
    level = spool.thrust
    spool.step(est(t + 0.02), t + 0.02, 150000.0)
    assert spool.thrust - level == cfg.spool_rate_per_s * 0.02  # level: full ramp rate
    held = spool.thrust
    spool.step(est(t + 0.04, pitch=cfg.spool_tilt_deg), t + 0.04, 150000.0)
    assert spool.thrust == held  # pivoting at the tilt limit: the ramp waits
    spool.step(est(t + 0.06, roll=2.0 * cfg.spool_tilt_deg), t + 0.06, 150000.0)
    assert spool.thrust < held  # beyond it: back off


def test_spool_reports_the_weight_at_lift_off_and_gives_up_on_a_load_it_cannot_level() -> None:
    cfg = TrimConfig()
    spool = SpoolUp(cfg, 60000.0)
    spool.start(est(0.0), 36500.0, 0.0)
    t = 0.0
    for _ in range(35):  # 0.7 s level on the floor: thrust climbs past the base
        t += 0.02
        spool.step(est(t), t, 150000.0)
    before = spool.thrust
    lifted = spool.step(est(t + 0.02, z=0.01 + 1.5 * cfg.spool_liftoff_m), t + 0.02, 150000.0)
    assert lifted.state == "lifted" and lifted.liftoff is not None
    # the thrust that started the rise (spool_liftoff_lag_s earlier), not the last one
    assert spool.base < lifted.liftoff < before
    lag = (before - lifted.liftoff) / cfg.spool_rate_per_s
    assert abs(lag - (cfg.spool_liftoff_lag_s - 0.02)) <= 0.021  # history at 20 ms ticks
    after = spool.step(est(t + 0.04), t + 0.04, 150000.0)
    assert after.state == "clearing" and not after.override  # the flight logic's thrust now

    stuck = SpoolUp(cfg, 60000.0)
    stuck.start(est(0.0), 36500.0, 0.0)
    t, state = 0.0, "spooling"
    while state == "spooling" and t < 20.0:
        t += 0.02
        state = stuck.step(est(t, pitch=5.0), t, 150000.0).state  # always tipped
    assert state == "stalled" and abs(t - cfg.spool_timeout_s) < 0.05
    assert stuck.thrust <= 0.75 * 36500.0  # it never pushed on while tipped


def test_a_stalled_spool_aborts_the_take_off() -> None:
    config = dataclasses.replace(
        StabilizerConfig(), trim=dataclasses.replace(TrimConfig(), spool_timeout_s=1.0)
    )
    s = Stabilizer(config)
    s.on_telemetry(tel(0, 0.0, z=0.01), 0.0)
    s.on_control(ctl("arm"), 0.0)
    s.tick(0.0)
    s.on_control(ctl("takeoff"), 0.0)
    thrusts = [0.0]
    for k in range(1, 200):
        t = 0.01 * k
        # Tipped on its foot all along; the motors run what they are sent.
        s.on_telemetry(tel(k, t, z=0.01, roll=6.0, thrust=thrusts[-1]), t)
        if k % 2 == 0:
            thrusts.append(s.tick(t).command.thrust)
    assert s.flight.state == "armed" and "aborted" in s.flight.reason
    assert max(thrusts) < 36500.0 and thrusts[-1] == 0.0


def test_hover_observer_learns_a_new_weight_from_the_vertical_speed() -> None:
    """A drone that needs 47,000 units to hover, believed to need 36,500: the observer
    finds the weight within 2 s while the altitude loop holds the speed near zero."""
    true_hover, hover = 47000.0, 36500.0
    obs = HoverObserver(3.0, delay_s=0.04)
    vz, dt, sent = 0.0, 0.02, []
    for k in range(150):
        t = k * dt
        thrust = hover - 20000.0 * vz  # what a loop damping the speed would send
        sent.append(thrust)
        obs.sent(t, thrust, 1.0)
        acting = sent[max(0, k - 2)]
        vz += GRAVITY_MS2 * (acting / true_hover - 1.0) * dt
        hover = obs.update(t, vz, hover, dt)
        if k == 100:
            assert abs(hover - true_hover) < 0.03 * true_hover
    assert abs(hover - true_hover) < 0.01 * true_hover
    assert abs(vz) < 0.05


def test_profile_brakes_faster_than_it_speeds_up_and_still_stops_at_the_goal() -> None:
    def run(brake: float | None) -> float:
        target, rate, t = 0.0, 0.0, 0.0
        while (target, rate) != (0.2, 0.0):
            target, rate = profile(target, rate, 0.2, 0.5, 0.3, 0.02, brake)
            t += 0.02
            assert target <= 0.2 and t < 5.0
        return t

    symmetric, braking = run(None), run(1.5)
    # bang-bang: 2 sqrt(0.2 / 0.3) = 1.63 s vs sqrt(2 x 0.2 x 1.8 / 0.45) = 1.26 s
    assert braking < 0.85 * symmetric and braking < 1.3


def test_heading_target_tracks_a_frame_spinning_on_the_floor_during_take_off() -> None:
    """A frame swung round its heavy foot at 60 deg/s: the yaw target (the firmware's yaw
    setpoint follows its rate) keeps up with the measured heading instead of lagging it
    through the acceleration-limited profile (8 deg behind, measured, which wound the
    firmware's yaw integrators up)."""
    flight = FlightLogic(FlightConfig())
    flight.control("arm", est(0.0), None)
    flight.zero_thrust_sent = 1
    flight.control("takeoff", est(0.0), 0.5)
    assert flight.begin_takeoff_if_ready(est(0.0))
    lead = FlightConfig().floor_yaw_lead_s
    worst, cmd = 0.0, None
    for k in range(1, 100):
        spinning = dataclasses.replace(est(0.02 * k, yaw=-1.2 * k), yaw_rate=-60.0)
        cmd = flight.command(spinning, 0.02 * k)
        assert flight.yaw_target is not None
        worst = max(worst, abs(flight.yaw_target - spinning.yaw))
    assert cmd is not None and abs(cmd.yawrate - 60.0) < 1e-6  # cflib sign: clockwise
    assert worst <= 60.0 * lead + 1e-6  # only the lead ahead of the frame
    # Airborne again, the profile takes over from where the target is: no jump.
    before = flight.yaw_target
    flight.command(dataclasses.replace(est(2.0, z=0.2, yaw=-118.8), yaw_rate=0.0), 2.0)
    assert abs(flight.yaw_target - before) < 60.0 * 0.02 + 1e-6


def test_no_tilt_command_while_the_frame_sits_on_the_floor() -> None:
    """Velocity damping on the floor only winds up the onboard integrators: level until
    the frame is off it, then the damping tilts against the drift as in flight."""
    flight = FlightLogic(FlightConfig())
    flight.control("arm", est(0.0), None)
    flight.zero_thrust_sent = 1
    flight.control("takeoff", est(0.0), 0.5)
    assert flight.begin_takeoff_if_ready(est(0.0))
    sliding = dataclasses.replace(est(0.02), vx=0.5, vy=0.0)
    on_floor = flight.command(sliding, 0.02)
    assert (on_floor.roll, on_floor.pitch) == (0.0, 0.0) and on_floor.thrust > 0.0
    airborne = dataclasses.replace(est(0.04, z=0.2), vx=0.5, vy=0.0)
    assert flight.command(airborne, 0.04).pitch < -1.0  # tilt back against +x drift


def test_spool_resumes_when_the_drone_sinks_back_and_aborts_when_it_tips_off_the_floor() -> None:
    cfg = TrimConfig()
    spool = SpoolUp(cfg, 60000.0)
    spool.start(est(0.0), 36500.0, 0.0)
    t = 0.0
    for _ in range(30):
        t += 0.02
        spool.step(est(t), t, 150000.0)
    assert spool.step(est(t + 0.02, z=0.04), t + 0.02, 150000.0).state == "lifted"
    assert spool.step(est(t + 0.04, z=0.05), t + 0.04, 150000.0).state == "clearing"
    back = spool.step(est(t + 0.3, z=0.01), t + 0.3, 150000.0)
    assert back.state == "spooling" and back.override  # too heavy to climb: spool on
    assert spool.step(est(t + 0.32, z=0.04), t + 0.32, 150000.0).state == "lifted"
    tipped = spool.step(
        est(t + 0.34, z=0.04, pitch=cfg.spool_abort_tilt_deg + 1.0), t + 0.34, 1.5e5
    )
    assert tipped.state == "stalled" and tipped.thrust == 0.0
