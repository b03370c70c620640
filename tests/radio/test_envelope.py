"""The envelope clamps legal-but-excessive setpoints and maps kinds to commands."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fogpilot.schemas import Setpoint
from fogpilot.services.radio.commands import Attitude, Hover, Stop
from fogpilot.services.radio.envelope import Envelope, apply_envelope


def sp(**fields: object) -> Setpoint:
    base: dict[str, object] = dict(
        uav="cf1", seq=1, stamp_ns=1, roll=0.0, pitch=0.0, yawrate=0.0, thrust=0
    )
    base.update(fields)
    return Setpoint.model_validate(base)


def test_attitude_inside_envelope_passes_unchanged() -> None:
    command, clamped = apply_envelope(
        sp(roll=10.0, pitch=-5.0, yawrate=30.0, thrust=40000), Envelope()
    )
    assert command == Attitude(10.0, -5.0, 30.0, 40000)
    assert not clamped


def test_attitude_is_clamped_to_tilt_yawrate_and_thrust() -> None:
    env = Envelope(max_tilt_deg=20.0, max_yawrate_dps=100.0, max_thrust=50000)
    command, clamped = apply_envelope(sp(roll=80.0, pitch=-45.0, yawrate=-700.0, thrust=65535), env)
    assert command == Attitude(20.0, -20.0, -100.0, 50000)
    assert clamped


def test_hover_and_stop_kinds() -> None:
    command, clamped = apply_envelope(
        sp(kind="hover", vx=2.0, vy=-0.5, yawrate=10.0, z=3.0), Envelope(max_z_m=2.0)
    )
    assert command == Hover(1.0, -0.5, 10.0, 2.0)
    assert clamped
    assert apply_envelope(sp(kind="stop", thrust=30000), Envelope()) == (Stop(), False)


def test_invalid_envelope_is_refused() -> None:
    with pytest.raises(ValueError):
        Envelope(max_tilt_deg=float("nan"))
    with pytest.raises(ValueError):
        Envelope(max_thrust=70000)


@given(
    roll=st.floats(-90, 90),
    pitch=st.floats(-90, 90),
    yawrate=st.floats(-720, 720),
    thrust=st.integers(0, 65535),
)
def test_any_valid_setpoint_ends_inside_the_envelope(
    roll: float, pitch: float, yawrate: float, thrust: int
) -> None:
    env = Envelope()
    command, _ = apply_envelope(sp(roll=roll, pitch=pitch, yawrate=yawrate, thrust=thrust), env)
    assert isinstance(command, Attitude)
    assert abs(command.roll) <= env.max_tilt_deg and abs(command.pitch) <= env.max_tilt_deg
    assert abs(command.yawrate) <= env.max_yawrate_dps
    assert 0 <= command.thrust <= env.max_thrust
