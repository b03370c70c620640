"""Unit and property tests of the stabilizer logic: filters, modes, flight, envelope."""

from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import KalmanFilter
from hypothesis import given, settings
from hypothesis import strategies as st

from fogpilot.schemas import Control, GestureCommand, ParamResult, Telemetry
from fogpilot.services.stabilizer.config import RATE_I_LIMIT, StabilizerConfig, TrimConfig
from fogpilot.services.stabilizer.correction import ParamRequest, TrimCorrection, paper_delta
from fogpilot.services.stabilizer.envelope import Envelope
from fogpilot.services.stabilizer.filters import AttitudeAxisFilter, unwrap_near, wrap_deg
from fogpilot.services.stabilizer.flight import Command
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.services.stabilizer.main import to_setpoint

UAV = "cf1"


def tel(seq: int, t: float, **kw: float) -> Telemetry:
    fields = dict(roll=0.0, pitch=0.0, yaw=0.0, thrust=0.0, z=0.0, vz=0.0)
    fields.update(kw)
    return Telemetry(uav=UAV, seq=seq, stamp_ns=1, drone_ms=int(round(t * 1000)), **fields)


def ctl(action: str, seq: int = 1) -> Control:
    return Control(uav=UAV, seq=seq, stamp_ns=1, action=action)  # type: ignore[arg-type]


def gesture(g: str, seq: int, heartbeat: bool = False) -> GestureCommand:
    return GestureCommand(
        uav=UAV,
        cam="cam0",
        seq=seq,
        stamp_ns=1,
        gesture=g,  # type: ignore[arg-type]
        heartbeat=heartbeat,
    )


def flying(config: StabilizerConfig | None = None) -> tuple[Stabilizer, float]:
    """A stabilizer driven to ``flying`` with synthetic telemetry at 0.5 m."""
    s = Stabilizer(config)
    t = 0.0
    s.on_telemetry(tel(0, t, z=0.5), t)
    assert s.on_control(ctl("arm"), t)
    s.tick(t)  # the zero-thrust handshake
    assert s.on_control(ctl("takeoff"), t)
    for k in range(1, 200):
        t = 0.01 * k
        s.on_telemetry(tel(k, t, z=0.5), t)
        s.on_gesture(gesture("none", k, heartbeat=True), t)
        if k % 2 == 0:
            s.tick(t)
    assert s.flight.state == "flying"
    return s, t


@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_is_in_range_and_equivalent(angle: float) -> None:
    w = wrap_deg(angle)
    assert -180.0 < w <= 180.0
    assert math.isclose(math.cos(math.radians(w)), math.cos(math.radians(angle)), abs_tol=1e-6)


@settings(max_examples=30, deadline=None)
@given(st.floats(-170.0, 170.0), st.floats(-30.0, 30.0))
def test_yaw_filter_never_jumps_across_the_wrap(start: float, rate: float) -> None:
    """A steady turn through +-180 deg: the unwrapped estimate moves smoothly."""
    f = AttitudeAxisFilter(unwrap=True)
    previous = None
    for k in range(400):
        t = 0.01 * k
        estimate = f.update(wrap_deg(start + rate * t * 10.0), t)
        if previous is not None:
            assert abs(estimate - previous) < 10.0
        previous = estimate
    assert previous is not None
    assert abs(wrap_deg(previous - (start + rate * 3.99 * 10.0))) < 3.0


def test_unwrap_near_picks_the_closest_branch() -> None:
    assert unwrap_near(-179.0, 179.0) == 181.0
    assert unwrap_near(179.0, -539.0) == -541.0


def test_roll_filter_converges_and_estimates_gyro_bias() -> None:
    f = AttitudeAxisFilter()
    for k in range(3000):
        f.update(5.0, 0.01 * k, gyro=2.0)  # still at 5 deg, gyro reads a 2 deg/s bias
    assert abs(f.angle - 5.0) < 0.1
    assert abs(f.bias - 2.0) < 0.2 and abs(f.rate) < 0.2


def test_paper_delta_as_written_and_guarded() -> None:
    assert paper_delta(10.0, 8.0, 1.0) == 0.2
    assert paper_delta(0.0, 3.0, 1.0) == 0.0  # E near 0: undefined, no correction
    assert paper_delta(1.5, 100.0, 1.0) == -1.0  # clamped


def test_arm_sends_zero_thrust_before_takeoff() -> None:
    s = Stabilizer()
    s.on_telemetry(tel(0, 0.0, z=0.0), 0.0)
    assert s.tick(0.0).command.kind == "stop"  # idle
    s.on_control(ctl("arm"), 0.0)
    s.on_control(ctl("takeoff"), 0.0)  # pending until the handshake went out
    first = s.tick(0.02).command
    assert first.kind == "attitude" and first.thrust == 0.0
    s.on_telemetry(tel(1, 0.03), 0.03)
    assert s.tick(0.04).command.thrust > 0.0
    assert s.flight.state == "takeoff"


def test_takeoff_refused_without_altitude() -> None:
    s = Stabilizer()
    s.on_telemetry(
        Telemetry(uav=UAV, seq=0, stamp_ns=1, roll=0.0, pitch=0.0, yaw=0.0, thrust=0.0), 0.0
    )
    s.on_control(ctl("arm"), 0.0)
    assert not s.on_control(ctl("takeoff"), 0.0)
    assert "altitude" in s.flight.reason


def test_gestures_step_targets_once_and_heartbeats_do_not() -> None:
    s, t = flying()
    z0, yaw0 = s.flight.z_goal, s.flight.yaw_goal
    assert z0 is not None and yaw0 is not None
    s.on_gesture(gesture("up", 1000), t)
    s.on_gesture(gesture("up", 1001, heartbeat=True), t)
    s.on_gesture(gesture("left", 1002), t)
    assert s.flight.z_goal == z0 + 0.2
    assert s.flight.yaw_goal == yaw0 + 30.0
    # The target slews at its rate limit, never jumps.
    before = s.flight.z_target
    s.on_telemetry(tel(2000, t + 0.01, z=0.5), t + 0.01)
    s.tick(t + 0.02)
    assert before is not None and s.flight.z_target is not None
    assert 0 < s.flight.z_target - before <= 0.5 * 0.04 + 1e-9


def test_stale_gesture_holds_and_liveliness_gone_holds() -> None:
    s, t = flying()
    s.on_gesture(gesture("up", 1000), t)
    s.set_gesture_alive(False)
    s.on_telemetry(tel(3000, t + 0.01, z=0.5), t + 0.01)
    s.tick(t + 0.02)
    assert s.flight.z_goal == s.flight.z_target  # frozen where it was
    assert s.snapshot(t + 0.02).gesture == "none"
    s.on_gesture(gesture("down", 1001), t + 0.03)  # ignored while the service is gone
    assert s.flight.z_goal == s.flight.z_target


def test_stale_telemetry_levels_descends_then_stops() -> None:
    s, t = flying()
    hover = s.flight.hover_thrust
    out = s.tick(t + 0.5).command
    assert out.roll == out.pitch == out.yawrate == 0.0
    assert 0 < out.thrust < hover
    assert s.flight.state == "landing"
    for k in range(1, 400):
        s.tick(t + 0.5 + 0.02 * k)
    assert str(s.flight.state) == "stopped"
    assert s.tick(t + 9.0).command.kind == "stop"


def test_tilt_beyond_60_deg_stops() -> None:
    s, t = flying()
    for k in range(1, 30):
        s.on_telemetry(tel(5000 + k, t + 0.01 * k, z=0.5, roll=min(80.0, 10.0 * k)), t + 0.01 * k)
    s.tick(t + 0.3)
    assert s.flight.state == "stopped"
    assert "tilt" in s.flight.reason


def _saturated(
    s: Stabilizer, t: float, steps: int, seq0: int, refuse: bool = False
) -> list[ParamRequest]:
    """Feed telemetry with both onboard roll integrals near their limits; the requests
    (each refused by the "radio" at once when ``refuse``)."""
    near = 0.9 * 500.0 * RATE_I_LIMIT
    params: list[ParamRequest] = []
    for k in range(1, steps):
        tk = t + 0.01 * k
        s.on_telemetry(
            tel(seq0 + k, tk, z=0.5, roll=-2.0, rate_roll_outi=near, att_roll_outi=55.0), tk
        )
        if k % 2 == 0:
            out = s.tick(tk).params
            params += out
            for p in out if refuse else []:
                s.on_param_result(_result(p.name, p.value, ok=False))
    return params


def test_trim_ramps_ki_smoothly_when_onboard_runs_out_and_restores_on_landing() -> None:
    s, t = flying(RAMP_ONLY)
    params = _saturated(s, t, 100, 6000)
    raised = [p.value for p in params if p.name == "pid_rate.roll_ki"]
    assert raised and 500.0 < raised[0] <= 530.0  # a small first increment, not a step
    assert all(
        b > a and b - a <= 0.2 * 150.0 + 0.1 for a, b in zip(raised, raised[1:], strict=False)
    )
    assert raised[-1] <= 1200.0
    assert not [p for p in params if p.name == "pid_rate.pitch_ki"]
    s.on_control(ctl("stop", 2), t + 1.0)
    restored = s.tick(t + 1.02).params
    assert any(p.name == "pid_rate.roll_ki" and p.value == 500.0 for p in restored)


def test_trim_leaves_ki_alone_while_the_attitude_integral_has_room() -> None:
    s, t = flying()
    near = 0.9 * 500.0 * RATE_I_LIMIT
    params = []
    for k in range(1, 100):
        tk = t + 0.01 * k
        s.on_telemetry(tel(6000 + k, tk, z=0.5, rate_roll_outi=near, att_roll_outi=10.0), tk)
        params += s.tick(tk).params if k % 2 == 0 else []
    assert params == [] and s.correction.trim == (0.0, 0.0)


# The gain adapter's own ramp, without the take-off preset (which would already sit at ki_max).
RAMP_ONLY = StabilizerConfig(trim=TrimConfig(takeoff_ki=0.0))


def _result(name: str, requested: float, ok: bool) -> ParamResult:
    return ParamResult(
        uav=UAV,
        seq=1,
        stamp_ns=1,
        name=name,
        requested=requested,
        ok=ok,
        applied=requested if ok else None,
        error="" if ok else "refused",
    )


def test_refused_gain_reverts_retries_then_gives_up() -> None:
    s, t = flying(RAMP_ONLY)
    correction = s.correction
    assert isinstance(correction, TrimCorrection)
    axis = correction.gains.axes["roll"]
    params = _saturated(s, t, 30, 6000)
    first = next(p for p in params if p.name == "pid_rate.roll_ki")
    s.on_param_result(_result(first.name, first.value, ok=False))
    assert axis.ki == 500.0  # the drone still runs the stock gain
    params = _saturated(s, t + 0.3, 200, 7000, refuse=True)
    retries = [p for p in params if p.name == "pid_rate.roll_ki"]
    assert len(retries) == 2  # two retries, then no more writes
    assert axis.given_up and axis.ki == 500.0


def test_confirmed_gain_is_what_the_drone_echoed() -> None:
    s, t = flying(RAMP_ONLY)
    correction = s.correction
    assert isinstance(correction, TrimCorrection)
    params = _saturated(s, t, 30, 6000)
    first = next(p for p in params if p.name == "pid_rate.roll_ki")
    s.on_param_result(
        ParamResult(
            uav=UAV,
            seq=1,
            stamp_ns=1,
            name=first.name,
            requested=first.value,
            ok=True,
            applied=first.value - 1.0,
        )
    )
    assert correction.gains.axes["roll"].confirmed == first.value - 1.0


def test_off_mode_passes_the_flight_command_through() -> None:
    s, t = flying(StabilizerConfig(correction="off"))
    s.on_telemetry(tel(7000, t + 0.01, z=0.5, roll=-3.0, rate_roll_outi=16000.0), t + 0.01)
    out = s.tick(t + 0.02)
    assert out.params == [] and s.correction.trim == (0.0, 0.0)


commands = st.builds(
    Command,
    kind=st.sampled_from(["attitude", "stop"]),
    roll=st.floats(-1e6, 1e6),
    pitch=st.floats(-1e6, 1e6),
    yawrate=st.floats(-1e6, 1e6),
    thrust=st.floats(-1e6, 1e6),
)


@given(st.lists(commands, min_size=1, max_size=30), st.floats(0.0, 0.2))
def test_envelope_never_emits_out_of_range(cmds: list[Command], dt: float) -> None:
    config = StabilizerConfig().envelope
    env = Envelope(config)
    for cmd in cmds:
        out = env.apply(cmd, dt)
        assert abs(out.roll) <= config.max_tilt_deg and abs(out.pitch) <= config.max_tilt_deg
        assert abs(out.yawrate) <= config.max_yawrate_dps
        assert 0.0 <= out.thrust <= config.max_thrust
        to_setpoint(UAV, out, 1, 1)  # always a valid wire message


def test_new_gesture_origin_rides_on_the_immediate_and_next_scheduled_setpoint() -> None:
    s, t = flying()
    msg = GestureCommand(
        uav=UAV, cam="cam0", seq=1000, stamp_ns=1, gesture="left", origin_stamp_ns=123456789
    )
    assert s.on_gesture(msg, t + 0.005)  # a target changed: publish now
    now = s.tick(t + 0.005, immediate=True)
    assert now.origin_stamp_ns == 123456789
    assert now.command.yawrate < 0.0  # counter-clockwise already commanded (cflib sign)
    assert s.tick(t + 0.02).origin_stamp_ns == 123456789  # the scheduled one, in case
    assert s.tick(t + 0.04).origin_stamp_ns == 0
    beat = GestureCommand(
        uav=UAV,
        cam="cam0",
        seq=1001,
        stamp_ns=1,
        gesture="left",
        heartbeat=True,
        origin_stamp_ns=5,
    )
    assert not s.on_gesture(beat, t + 0.05)
    assert s.tick(t + 0.06).origin_stamp_ns == 0  # heartbeats carry no new origin


def test_gesture_that_changes_nothing_asks_for_no_immediate_setpoint() -> None:
    s, t = flying()
    assert not s.on_gesture(gesture("none", 1000), t)
    for k in range(20):  # up to the altitude ceiling, then nothing moves
        s.on_gesture(gesture("up" if k % 2 == 0 else "none", 1001 + k), t)
    assert s.flight.z_goal == s.config.flight.max_height_m
    assert not s.on_gesture(gesture("up", 2000), t)


def test_steady_state_filter_matches_the_full_filterpy_filter() -> None:
    """After warm-up the fast path runs; it tracks what the full filter would."""
    fast = AttitudeAxisFilter()
    reference = KalmanFilter(dim_x=3, dim_z=2)
    reference.x = np.array([[0.0], [0.0], [0.0]])
    reference.P = np.diag([0.25, 100.0, 4.0])
    reference.F, reference.Q = fast.model(0.01)
    h, r = fast.measurement(True)
    worst = 0.0
    for k in range(1000):
        angle, gyro = 10.0 * math.sin(0.02 * k), 11.5 * math.cos(0.02 * k) + 0.5
        fast.update(angle, 0.01 * k, gyro=gyro)
        if k:
            reference.predict()
        reference.update(np.array([[angle], [gyro]]), R=r, H=h)
        worst = max(worst, abs(fast.angle - float(reference.x[0, 0])))
    assert fast.steady
    assert worst < 0.1  # deg (angle noise is 0.5 deg)
    fast.update(0.0, 10.5)  # a gap and no gyro: back to the full filter
    assert not fast.steady


def test_target_profile_brakes_to_rest_at_the_goal() -> None:
    from fogpilot.services.stabilizer.flight import profile

    target, rate, peak, t = 0.0, 0.0, 0.0, 0.0
    while (target, rate) != (30.0, 0.0):
        target, rate = profile(target, rate, 30.0, 90.0, 180.0, 0.02)
        peak, t = max(peak, rate), t + 0.02
        assert target <= 30.0 and t < 2.0  # never past the goal
    assert peak <= 90.0 and 0.7 <= t <= 1.0  # ~2 sqrt(30 / 180) = 0.82 s, in 20 ms steps


def test_heading_hold_feeds_the_rate_forward_and_corrects_drift_only_at_rest() -> None:
    s, t = flying()
    s.on_gesture(gesture("left", 2000), t)
    est = s.estimate
    assert est is not None
    moving = s.flight.command(est, t + 0.1)
    assert moving.yawrate == -s.flight._target_yaw_rate  # pure feed-forward (cflib sign)
    s.flight.yaw_goal = s.flight.yaw_target = est.yaw + 0.5  # inside the deadband
    s.flight._target_yaw_rate = 0.0
    assert s.flight.command(est, t + 0.12).yawrate == 0.0
