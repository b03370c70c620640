"""Failsafes: a radio fade resumes the flight, lost gesture input holds then lands.

Logic-level tests with synthetic telemetry, and closed-loop tests flying the virtual
Crazyflie in simulated time (the physics decides whether the drone fell or landed).
"""

from __future__ import annotations

from fogpilot.schemas import Control, GestureCommand, LinkStatus, Telemetry
from fogpilot.services.stabilizer.config import EnvelopeConfig, StabilizerConfig
from fogpilot.services.stabilizer.failsafe import BlindDescent
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.services.stabilizer.simloop import Event, Run, Scenario, simulate

UAV = "cf1"
TAKEOFF = (Event(0.0, action="arm"), Event(0.1, action="takeoff", height=0.5))


def _tel(seq: int, t: float, z: float = 0.5) -> Telemetry:
    return Telemetry(
        uav=UAV, seq=seq, stamp_ns=1, drone_ms=int(t * 1000), roll=0.0, pitch=0.0, yaw=0.0,
        thrust=0.0, z=z, vz=0.0,
    )  # fmt: skip


def _beat(seq: int) -> GestureCommand:
    return GestureCommand(uav=UAV, cam="cam0", seq=seq, stamp_ns=1, gesture="none", heartbeat=True)


def _flying(gestures: bool = True) -> tuple[Stabilizer, float]:
    s = Stabilizer()
    s.on_telemetry(_tel(0, 0.0), 0.0)
    s.on_control(Control(uav=UAV, seq=1, stamp_ns=1, action="arm"), 0.0)
    s.tick(0.0)
    s.on_control(Control(uav=UAV, seq=2, stamp_ns=1, action="takeoff"), 0.0)
    t = 0.0
    for k in range(1, 200):
        t = 0.01 * k
        s.on_telemetry(_tel(k, t), t)
        if gestures:
            s.on_gesture(_beat(k), t)
        if k % 2 == 0:
            s.tick(t)
    assert s.flight.state == "flying"
    return s, t


def test_blind_descent_limits_the_sink_rate_and_cuts_after_reaching_the_floor() -> None:
    cfg = EnvelopeConfig()
    blind = BlindDescent(cfg, 0.0, 0.5, 36500.0, "flying", 0.5)
    assert blind.thrust(0.1) == 36500.0 - cfg.failsafe_descent_thrust
    assert 36500.0 - cfg.failsafe_descent_thrust < blind.thrust(1.0) < 36500.0
    assert not blind.cut_due(0.5 / cfg.failsafe_descent_ms)  # still on its way down
    assert blind.cut_due(cfg.failsafe_cut_s + 0.01)
    assert blind.may_resume(1.5, 0.3) and not blind.may_resume(1.5, 0.05)
    assert not blind.may_resume(cfg.telemetry_resume_s + 0.1, 0.3)


def test_telemetry_back_within_the_window_resumes_the_held_targets() -> None:
    s, t = _flying()
    goal = s.flight.z_goal
    s.tick(t + 0.4)
    assert "stale" in s.flight.reason
    back = t + 1.5
    s.on_gesture(_beat(4000), t + 0.8)  # the gesture stream is fine during the fade
    s.on_telemetry(_tel(5000, back, z=0.3), back)
    s.tick(back)
    assert s.flight.state == "flying" and s.flight.z_goal == goal
    assert s.flight.z_target is not None  # slews back up from where it is: no thrust step
    assert 0.3 <= s.flight.z_target <= 0.36


def test_telemetry_back_too_late_keeps_landing_from_where_the_drone_is() -> None:
    s, t = _flying()
    s.tick(t + 0.4)
    back = t + 0.4 + EnvelopeConfig().telemetry_resume_s + 0.5
    s.on_telemetry(_tel(5000, back, z=0.2), back)
    s.tick(back)
    assert s.flight.state == "landing" and s.flight.z_target is not None
    assert 0.15 <= s.flight.z_target <= 0.2


def _link(failsafe: str) -> LinkStatus:
    return LinkStatus.model_validate(
        {"uav": UAV, "seq": 1, "stamp_ns": 1, "state": "connected", "failsafe": failsafe}
    )


def test_a_flight_the_radio_failsafe_landed_ends_and_never_lifts_off_by_itself() -> None:
    s, t = _flying()
    # The bus came back while the radio was still descending: our flight resumed, the
    # radio (which ignores the stream until a zero-thrust setpoint) went on landing.
    s.on_link(_link("descend"))
    s.on_telemetry(_tel(3000, t + 0.02, z=0.3), t + 0.02)
    s.tick(t + 0.02)
    assert s.flight.state == "flying"  # in the air the radio's own descent is under way
    s.on_link(_link("stopped"))
    states = []
    for k in range(1, 300):  # 3 s on the floor, where the radio put it
        now = t + 0.02 + 0.01 * k
        s.on_telemetry(_tel(3000 + k, now, z=0.01), now)
        s.on_gesture(_beat(3000 + k), now)
        if k % 2 == 0:
            s.tick(now)
            states.append(s.flight.state)
    assert "radio's failsafe landed" in s.flight.reason or s.flight.state == "armed", s.flight
    assert s.flight.state == "armed"
    assert "takeoff" not in states  # no re-lift of its own (a touchdown would respool)


def test_a_stale_radio_failsafe_status_does_not_end_a_take_off() -> None:
    s = Stabilizer()
    s.on_link(_link("stopped"))  # the latch the armed zero-thrust setpoints release
    s.on_telemetry(_tel(0, 0.0, z=0.01), 0.0)
    s.on_control(Control(uav=UAV, seq=1, stamp_ns=1, action="arm"), 0.0)
    s.tick(0.0)
    s.on_control(Control(uav=UAV, seq=2, stamp_ns=1, action="takeoff"), 0.0)
    s.tick(0.02)
    s.on_telemetry(_tel(1, 0.03, z=0.01), 0.03)
    s.tick(0.04)
    assert s.flight.state == "takeoff"


def test_lost_gestures_hold_then_land_and_a_returning_stream_does_not_take_off() -> None:
    s, t = _flying()
    s.set_gesture_alive(False)
    k = 0
    while s.flight.state == "flying":
        k += 1
        s.on_telemetry(_tel(6000 + k, t + 0.01 * k), t + 0.01 * k)
        s.tick(t + 0.01 * k)
        assert k < 300
    assert 2.0 <= 0.01 * k <= 2.1 and "gesture" in s.flight.reason
    s.set_gesture_alive(True)
    s.on_gesture(_beat(9000), t + 0.01 * k)
    s.tick(t + 0.01 * (k + 1))
    assert s.flight.state == "landing"


def test_without_any_gesture_input_the_drone_just_holds() -> None:
    s, t = _flying(gestures=False)
    for k in range(1, 500):
        s.on_telemetry(_tel(7000 + k, t + 0.01 * k), t + 0.01 * k)
        s.tick(t + 0.01 * k)
    assert s.flight.state == "flying"


def _fly(duration: float, **kw: object) -> Run:
    return simulate(Scenario(StabilizerConfig(), TAKEOFF, duration, seed=3, **kw))  # type: ignore[arg-type]


def test_closed_loop_radio_fade_of_1_5_s_does_not_end_the_flight() -> None:
    run = _fly(10.0, telemetry_gaps=((5.0, 1.5),))
    during = [s for s in run.samples if 5.0 <= s.t <= 10.0]
    sink = min((b.z - a.z) / 0.01 for a, b in zip(during, during[1:], strict=False))
    assert min(s.z for s in during) > 0.15 and sink > -0.5  # a controlled descent
    assert run.samples[-1].flight == "flying" and abs(run.samples[-1].z - 0.5) < 0.05
    assert max(s.tilt for s in during) < 5.0 and not run.lock_reason


def test_closed_loop_long_fade_lands_softly() -> None:
    run = _fly(12.0, telemetry_gaps=((5.0, 6.0),))
    during = [s for s in run.samples if s.t >= 5.0]
    sink = min((b.z - a.z) / 0.01 for a, b in zip(during, during[1:], strict=False))
    assert sink > -0.6 and run.samples[-1].z < 0.03 and run.samples[-1].flight != "flying"


def test_closed_loop_gesture_death_lands_well_within_5_s() -> None:
    run = _fly(12.0, gesture_dies_s=5.0)
    down = next(s.t for s in run.samples if s.t > 5.0 and s.flight in ("armed", "stopped"))
    assert down - 5.0 < 4.0
    assert run.samples[-1].z < 0.03 and not run.lock_reason
    held = [s for s in run.samples if 5.0 <= s.t < 7.0]
    assert all(s.flight == "flying" and abs(s.z - 0.5) < 0.05 for s in held)


def test_closed_loop_gesture_back_within_the_hold_keeps_flying() -> None:
    run = _fly(10.0, gesture_dies_s=5.0, gesture_returns_s=6.5)
    assert all(s.flight == "flying" for s in run.samples if s.t > 5.0)


def test_closed_loop_a_radio_fade_while_holding_does_not_forget_the_lost_gestures() -> None:
    """Gestures die, then the radio fades for 1 s while the drone holds: the resumed flight
    still lands (it used to hold for ever: the fade's descent counted as a new flight)."""
    run = _fly(14.0, gesture_dies_s=5.0, telemetry_gaps=((5.5, 1.0),))
    resumed = [s for s in run.samples if 6.5 < s.t < 7.0]
    assert resumed and all(s.flight == "flying" for s in resumed)  # the fade resumed
    down = next((s.t for s in run.samples if s.t > 7.0 and s.flight in ("armed", "stopped")), None)
    assert down is not None and down - 5.0 < 6.0, run.samples[-1]
    assert run.samples[-1].z < 0.03 and not run.lock_reason
