"""A take-off whose thrust the drone does not run: the thrust-lock handshake is sent again.

Closed loop against the virtual Crazyflie (whose commander models the firmware's thrust
lock) in simulated time, plus the watch's rules on their own.
"""

from __future__ import annotations

from fogpilot.schemas import Control, GestureCommand, Telemetry
from fogpilot.services.stabilizer.config import ThrustLockConfig
from fogpilot.services.stabilizer.logic import Stabilizer
from fogpilot.services.stabilizer.simloop import read_telemetry, send
from fogpilot.services.stabilizer.thrustlock import ThrustLockWatch
from fogpilot.sim.vehicle import VirtualCrazyflie

UAV = "cf1"
DT = 0.01  # s, telemetry period; setpoints every other step (50 Hz)


class _Flight:
    """The stabilizer flying one virtual Crazyflie, telemetry and setpoints every step."""

    def __init__(self) -> None:
        self.stab = Stabilizer()
        self.vehicle = VirtualCrazyflie(seed=3)
        self.t = 0.0
        self.seq = 0
        self.states: list[tuple[float, str, str]] = []

    def _next(self) -> int:
        self.seq += 1
        return self.seq

    def control(self, action: str, height: float | None = None) -> bool:
        msg = Control(uav=UAV, seq=self._next(), stamp_ns=1, action=action, height=height)
        return self.stab.on_control(msg, self.t)

    def run(self, seconds: float) -> None:
        steps = int(round(seconds / DT))
        for _ in range(steps):
            self.t = round(self.t + DT, 6)
            self.vehicle.advance(self.t)
            self.stab.on_telemetry(read_telemetry(self.vehicle, self._next(), 1), self.t)
            beat = GestureCommand(
                uav=UAV, cam="cam0", seq=self._next(), stamp_ns=1, gesture="none", heartbeat=True
            )
            self.stab.on_gesture(beat, self.t)
            if self.seq % 4 < 2:  # every other step
                out = self.stab.tick(self.t)
                send(self.vehicle, out.command)
                for request in out.params:
                    self.vehicle.set_param(request.name, request.value)
            flight = self.stab.flight
            if not self.states or self.states[-1][1:] != (flight.state, flight.reason):
                self.states.append((self.t, flight.state, flight.reason))


def test_a_drone_that_rebooted_after_the_handshake_still_takes_off() -> None:
    f = _Flight()
    assert f.control("arm")
    f.run(0.3)  # armed: zero-thrust setpoints open the thrust lock
    assert not f.vehicle.firmware.commander.thrust_locked
    # The drone reboots now (a brown-out, a battery swap): its thrust lock is closed again,
    # and the next setpoint it sees is the take-off's thrust.
    f.vehicle = VirtualCrazyflie(seed=4)
    assert f.vehicle.firmware.commander.thrust_locked
    assert f.control("takeoff", 0.5)
    f.run(6.0)
    reasons = [reason for _, _, reason in f.states]
    assert any("thrust-lock handshake 1" in r for r in reasons), f.states
    assert f.stab.flight.state == "flying", f.states
    assert abs(f.vehicle.log("stateEstimate.z") - 0.5) < 0.1
    # The stuck attempt taught the hover estimate nothing.
    assert f.stab.flight.hover_thrust < 1.3 * f.stab.config.flight.hover_thrust


def test_a_drone_that_never_runs_the_thrust_aborts_the_take_off_with_that_reason() -> None:
    s = Stabilizer()

    def telemetry(seq: int, t: float) -> Telemetry:
        # Motors off whatever is sent: the firmware's thrust stays 0.
        return Telemetry(
            uav=UAV, seq=seq, stamp_ns=1, drone_ms=int(t * 1000), roll=0.0, pitch=0.0,
            yaw=0.0, thrust=0.0, z=0.01, vz=0.0,
        )  # fmt: skip

    s.on_telemetry(telemetry(0, 0.0), 0.0)
    s.on_control(Control(uav=UAV, seq=1, stamp_ns=1, action="arm"), 0.0)
    s.tick(0.0)
    s.on_control(Control(uav=UAV, seq=2, stamp_ns=1, action="takeoff"), 0.0)
    reasons: list[str] = []
    for k in range(1, 1000):
        t = 0.01 * k
        s.on_telemetry(telemetry(k, t), t)
        if k % 2 == 0:
            s.tick(t)
        if not reasons or reasons[-1] != s.flight.reason:
            reasons.append(s.flight.reason)
    retries = ThrustLockConfig().retries
    assert sum("thrust-lock handshake" in r for r in reasons) == retries, reasons
    assert s.flight.state == "armed"
    assert "does not run the thrust" in s.flight.reason
    # Well before the spool-up's own timeout would have called it a load it cannot level.
    assert not any("cannot level" in r for r in reasons)


def test_watch_needs_fresh_telemetry_thrust_sent_and_the_whole_detection_time() -> None:
    cfg = ThrustLockConfig()
    watch = ThrustLockWatch(cfg)
    t = 0.0
    # Sending thrust, drone reports zero, but the telemetry is stale: nothing is decided.
    for _ in range(100):
        t += 0.02
        assert not watch.update(t, 30000.0, 0.0, 0.5)
    # Fresh telemetry: due after detect_s, not before.
    start = t
    due_at = None
    while due_at is None and t < start + 2.0:
        t += 0.02
        if watch.update(t, 30000.0, 0.0, 0.01):
            due_at = t
    assert due_at is not None and cfg.detect_s <= due_at - start <= cfg.detect_s + 0.05
    # The motors answer: the window starts over.
    for _ in range(10):
        t += 0.02
        watch.update(t, 30000.0, 0.0, 0.01)
    assert not watch.update(t + 0.02, 30000.0, 20000.0, 0.01)
    assert not watch.update(t + 0.04 + cfg.detect_s / 2, 30000.0, 0.0, 0.01)
    # Little thrust sent (the fast spool's first ticks) decides nothing either.
    assert not watch.update(t + 5.0, 500.0, 0.0, 0.01)
    assert watch.handshakes == 1 and not watch.exhausted
    watch.new_takeoff()
    assert watch.handshakes == 0
