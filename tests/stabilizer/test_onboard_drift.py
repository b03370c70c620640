"""The onboard estimate's acceleration error (``onboarddrift``, ``TrimConfig.onboard_drift_comp``).
Units: deg, m/s, s."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fogpilot.services.stabilizer.config import StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.correction import Attitude, TrimCorrection
from fogpilot.services.stabilizer.onboarddrift import GRAVITY_MS2, OnboardDrift
from fogpilot.sim.sensors import ImuSample, MahonyEstimator
from tests.stabilizer.test_relief import ROOMY, loaded_estimate

DT = 0.004  # the firmware's estimator period (250 Hz)


def _mahony_pitch_deg(est: MahonyEstimator) -> float:
    """Nose-down pitch (deg) of the estimator's quaternion (command frame)."""
    q0, q1, q2, q3 = est.qw, est.qx, est.qy, est.qz
    return math.degrees(math.asin(max(-1.0, min(1.0, 2.0 * (q0 * q2 - q3 * q1)))))


def test_constant_velocity_has_no_error() -> None:
    drift = OnboardDrift()
    for k in range(500):
        roll, pitch = drift.update(0.01 * k, 1.5, -0.7, 30.0)
    assert abs(roll) < 1e-9 and abs(pitch) < 1e-9


def test_steady_acceleration_reads_as_less_lean() -> None:
    """Accelerating forward at 1 m/s^2 for long: the estimate reads atan(a/g) less
    nose-down; yawed 90 deg (CCW) the same world acceleration is to the body's right."""
    for yaw, axis in ((0.0, 1), (90.0, 0)):
        drift = OnboardDrift()
        out = (0.0, 0.0)
        for k in range(3000):
            out = drift.update(0.01 * k, 1.0 * 0.01 * k, 0.0, yaw)
        assert out[axis] == pytest.approx(-math.degrees(1.0 / GRAVITY_MS2), rel=0.005)
        assert abs(out[1 - axis]) < 0.01


def test_matches_the_firmware_filter() -> None:
    """The sim's firmware filter (sensfusion6), fed a drone pitched 5 deg nose down whose
    thrust accelerates it forward (the accelerometer reads thrust only, along body z): after
    1.5 s its estimate reads the lean short by what the drift model predicts; a Kp off by 2x
    would not match."""
    lean = math.radians(5.0)
    mahony = MahonyEstimator()
    # Start at the true attitude: nose down by ``lean`` about body y (cflib pitch > 0).
    mahony.reset(math.cos(lean / 2.0), 0.0, math.sin(lean / 2.0), 0.0)
    accel = GRAVITY_MS2 * math.tan(lean)
    drift, wrong = OnboardDrift(), OnboardDrift(kp_per_s=0.8)
    steps = int(1.5 / DT)
    for k in range(steps + 1):
        t = k * DT
        if k:
            mahony.update(ImuSample(ax=0.0, ay=0.0, az=1.0 / math.cos(lean)), DT)
        predicted = drift.update(t, accel * t, 0.0, 0.0)[1]
        off = wrong.update(t, accel * t, 0.0, 0.0)[1]
    measured = _mahony_pitch_deg(mahony) - math.degrees(lean)
    assert measured < -1.0  # the filter does drift toward level
    assert predicted == pytest.approx(measured, abs=0.1)
    assert abs(off - measured) > 0.3


def _correct(on: bool, vx: float) -> Attitude:
    trim = dataclasses.replace(TrimConfig(), onboard_drift_comp=on)
    corr = TrimCorrection(dataclasses.replace(StabilizerConfig(), trim=trim))
    corr.spool.state = "idle"
    out = Attitude(0.0, 0.0, 0.0)
    for k in range(100):  # accelerating forward at 2 m/s^2 for 2 s
        t = 0.02 * k
        est = dataclasses.replace(loaded_estimate(ROOMY, vx=vx + 2.0 * t), t=t)
        out = corr.correct(Attitude(0.0, 0.0, 0.0), est, t, airborne=True)
    return out


def test_setpoint_carries_the_drift() -> None:
    """Flag on: accelerating forward, the estimate under-reads the lean, so the setpoint
    asks for that much less (the firmware holds its estimate there: the true tilt is the
    one the fog wants); flag off: nothing."""
    on, off = _correct(True, 0.0), _correct(False, 0.0)
    expected = OnboardDrift()
    for k in range(100):
        t = 0.02 * k
        _, pitch = expected.update(t, 2.0 * t, 0.0, 0.0)
    assert pitch < -1.0
    assert on.pitch - off.pitch == pytest.approx(pitch, abs=0.05)
    assert on.roll - off.roll == pytest.approx(0.0, abs=0.05)


def _correct_phase(hold_only: bool, taking_off: bool, climbing: bool) -> Attitude:
    trim = dataclasses.replace(
        TrimConfig(), onboard_drift_comp=True, onboard_drift_hold_only=hold_only
    )
    corr = TrimCorrection(dataclasses.replace(StabilizerConfig(), trim=trim))
    corr.spool.state = "idle"
    out = Attitude(0.0, 0.0, 0.0)
    for k in range(100):  # accelerating forward at 2 m/s^2 for 2 s
        t = 0.02 * k
        est = dataclasses.replace(loaded_estimate(ROOMY, vx=2.0 * t), t=t)
        out = corr.correct(
            Attitude(0.0, 0.0, 0.0), est, t, airborne=True, taking_off=taking_off,
            climbing=climbing,
        )  # fmt: skip
    return out


def test_hold_only_carries_the_drift_while_holding_and_none_in_a_climb() -> None:
    """``onboard_drift_hold_only``: holding a height the setpoint carries the drift as
    with the compensation alone; in a take-off or an up stroke's climb it carries none
    (the roomy motors leave no relief lean, so only the phase decides)."""
    full = _correct(True, 0.0)
    off = _correct(False, 0.0)
    assert full.pitch - off.pitch < -1.0
    held = _correct_phase(True, taking_off=False, climbing=False)
    assert held.pitch == pytest.approx(full.pitch, abs=1e-9)
    for phase in ({"taking_off": True, "climbing": False}, {"taking_off": False, "climbing": True}):
        climb = _correct_phase(True, **phase)
        plain = _correct_phase(False, **phase)
        assert plain.pitch < climb.pitch - 1.0  # without hold-only the drift is carried
