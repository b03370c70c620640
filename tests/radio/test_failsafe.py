"""Failsafe timings on a fake clock: level after 200 ms, descent after 1.5 s more, stop."""

from __future__ import annotations

import pytest

from fogpilot.services.radio.commands import Attitude, Hover, Stop
from fogpilot.services.radio.failsafe import Failsafe, FailsafeConfig

T0 = 100.0
FLY = Attitude(10.0, -3.0, 20.0, 40000)


def flying(mode: str = "auto") -> Failsafe:
    failsafe = Failsafe(FailsafeConfig(height_mode=mode))  # type: ignore[arg-type]
    assert failsafe.setpoint(FLY, T0)
    return failsafe


def test_fresh_setpoint_is_forwarded_until_stale() -> None:
    failsafe = flying()
    assert failsafe.command(T0 + 0.199) == FLY
    assert failsafe.state == "none"
    assert failsafe.command(T0 + 0.2) == Attitude(0.0, 0.0, 0.0, 40000)
    assert failsafe.state == "level"


def test_level_then_thrust_ramp_then_latched_stop() -> None:
    failsafe = flying()
    assert failsafe.command(T0 + 1.69) == Attitude(0.0, 0.0, 0.0, 40000)
    start = T0 + 0.2 + 1.5
    half = failsafe.command(start + 1.0)
    assert failsafe.state == "descend"
    assert half == Attitude(0.0, 0.0, 0.0, 20000)
    assert failsafe.command(start + 2.0) == Stop()
    assert failsafe.state == "stopped"
    # The stream coming back at flight thrust must not restart the motors.
    assert not failsafe.setpoint(FLY, start + 3.0)
    assert failsafe.command(start + 3.0) == Stop()
    # A zero-thrust setpoint is the handshake that releases the latch.
    assert failsafe.setpoint(Attitude(0.0, 0.0, 0.0, 0), start + 4.0)
    assert failsafe.state == "none"


def test_a_short_gap_during_level_resumes_flight() -> None:
    failsafe = flying()
    assert failsafe.command(T0 + 0.5) == Attitude(0.0, 0.0, 0.0, 40000)
    assert failsafe.setpoint(FLY, T0 + 0.6)
    assert failsafe.command(T0 + 0.61) == FLY and failsafe.state == "none"


def test_descent_ignores_the_stream() -> None:
    failsafe = flying()
    failsafe.command(T0 + 1.8)
    assert failsafe.state == "descend"
    assert not failsafe.setpoint(FLY, T0 + 1.9)


def test_hover_failsafe_uses_fresh_telemetry_height() -> None:
    failsafe = flying()
    failsafe.height(0.9, T0 + 0.1)
    assert failsafe.command(T0 + 0.25) == Hover(0.0, 0.0, 0.0, 0.9)
    descent_start = T0 + 1.7
    command = failsafe.command(descent_start + 1.0)
    assert isinstance(command, Hover)
    assert command.z == pytest.approx(0.6)
    # 0.9 m at 0.3 m/s reaches the 5 cm ground target after ~2.83 s; the motors stay on
    # until telemetry confirms the drone got down (or settle_s passes).
    assert failsafe.command(descent_start + 2.9) == Hover(0.0, 0.0, 0.0, 0.05)
    failsafe.height(0.3, descent_start + 2.9)
    assert failsafe.command(descent_start + 3.0) == Hover(0.0, 0.0, 0.0, 0.05)
    failsafe.height(0.08, descent_start + 3.1)
    assert failsafe.command(descent_start + 3.1) == Stop()


def test_hover_descent_gives_up_waiting_after_settle_time() -> None:
    failsafe = Failsafe(FailsafeConfig())
    failsafe.setpoint(Hover(0.0, 0.0, 0.0, 0.35), T0)
    descent_start = T0 + 1.7
    assert failsafe.command(descent_start + 1.0 + 1.9) == Hover(0.0, 0.0, 0.0, 0.05)
    assert failsafe.command(descent_start + 1.0 + 2.01) == Stop()


def test_stale_height_or_attitude_mode_holds_thrust() -> None:
    failsafe = flying()
    failsafe.height(0.9, T0 - 1.0)  # older than height_fresh_s at the deadline
    assert failsafe.command(T0 + 0.25) == Attitude(0.0, 0.0, 0.0, 40000)
    forced = flying("attitude")
    forced.height(0.9, T0 + 0.1)
    assert forced.command(T0 + 0.25) == Attitude(0.0, 0.0, 0.0, 40000)


def test_hover_stream_levels_at_its_own_height_without_telemetry() -> None:
    failsafe = Failsafe(FailsafeConfig())
    failsafe.setpoint(Hover(0.5, 0.0, 10.0, 1.2), T0)
    assert failsafe.command(T0 + 0.3) == Hover(0.0, 0.0, 0.0, 1.2)


def test_stop_is_immediate_and_latched_until_arm() -> None:
    failsafe = flying()
    failsafe.stop(T0 + 0.05)
    assert failsafe.command(T0 + 0.05) == Stop()
    assert not failsafe.setpoint(FLY, T0 + 0.06)
    failsafe.arm(T0 + 0.1)
    assert failsafe.state == "none"
    assert failsafe.command(T0 + 0.1) is None  # nothing until a new setpoint
    assert failsafe.setpoint(FLY, T0 + 0.2)


def test_nothing_before_the_first_setpoint_and_age() -> None:
    failsafe = Failsafe(FailsafeConfig())
    assert failsafe.command(T0 + 10) is None
    assert failsafe.age(T0) is None
    failsafe.setpoint(FLY, T0)
    assert failsafe.age(T0 + 0.3) == pytest.approx(0.3)


def test_stream_that_ended_on_stop_goes_to_stopped() -> None:
    failsafe = Failsafe(FailsafeConfig())
    failsafe.setpoint(Stop(), T0)
    assert failsafe.command(T0 + 0.3) == Stop()
    assert failsafe.state == "stopped"


def test_bad_config_is_refused() -> None:
    with pytest.raises(ValueError):
        FailsafeConfig(level_s=0)
