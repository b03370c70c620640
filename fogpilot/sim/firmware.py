"""The Crazyflie firmware model: the 1 kHz stabilizer loop and its supervisor.

Per 1 ms tick, as the firmware's stabilizer task: the estimator runs at 250 Hz, the
commander and the attitude+rate controller at 500 Hz, the hover (position) controller at
100 Hz, then the mixer sets the four motor commands (0..65535, M1 front right, M2 back
right, M3 back left, M4 front left). The supervisor stops the motors for good (latched) when
the setpoint watchdog times out in flight or the drone tumbles.

Time is an argument (seconds); nothing here reads a clock.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from fogpilot.sim.commander import Commander, Mode, Setpoint, Watchdog
from fogpilot.sim.physics import quaternion_euler_deg
from fogpilot.sim.pid import AttitudeRateController, wrap_deg
from fogpilot.sim.position import HoverController
from fogpilot.sim.sensors import ImuSample, MahonyEstimator

TICK_S = 0.001
CONTROL_DT_S = 0.002  # 500 Hz
ESTIMATOR_DT_S = 0.004  # 250 Hz
POSITION_DT_S = 0.01  # 100 Hz
MOTOR_MAX = 65535
TUMBLE_TILT_COS = 0.5  # 60 deg
TUMBLE_TILT_S = 1.0
UPSIDE_DOWN_S = 0.1


def mix(thrust: float, roll: float, pitch: float, yaw: float) -> tuple[int, int, int, int]:
    """Quad-X mixer with excess subtraction: any command over 65535 is taken off all four
    motors (keeping the attitude authority), then each is clipped to 0..65535."""
    r, p, y = int(roll / 2.0), int(pitch / 2.0), int(yaw)
    t = int(thrust)
    m1, m2, m3, m4 = t - r + p + y, t - r - p - y, t + r - p + y, t + r + p - y
    excess = max(m1, m2, m3, m4) - MOTOR_MAX
    if excess > 0:
        m1, m2, m3, m4 = m1 - excess, m2 - excess, m3 - excess, m4 - excess
    return (
        min(max(m1, 0), MOTOR_MAX),
        min(max(m2, 0), MOTOR_MAX),
        min(max(m3, 0), MOTOR_MAX),
        min(max(m4, 0), MOTOR_MAX),
    )


@dataclass(slots=True)
class EstimatedState:
    """What the firmware believes. Attitude in the legacy convention (deg): roll > 0 right
    down, pitch > 0 nose up, yaw CCW; position (m) and velocity (m/s) in the world frame as
    a flow deck provides them."""

    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0


@dataclass(slots=True)
class ControlOutput:
    """Last controller output: thrust and roll/pitch/yaw terms (command units)."""

    thrust: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    roll_des: float = 0.0
    pitch_des: float = 0.0
    yaw_des: float = 0.0


class Firmware:
    """Stabilizer loop. Call :meth:`tick` once per millisecond with the tick's time."""

    def __init__(self) -> None:
        self.commander = Commander()
        self.attitude = AttitudeRateController()
        self.hover = HoverController()
        self.estimator = MahonyEstimator()
        self.estimate = EstimatedState()
        self.control = ControlOutput()
        self.motors: tuple[int, int, int, int] = (0, 0, 0, 0)
        self.imu = ImuSample()
        self.watchdog = Watchdog.OK
        self.locked = False  # motors stopped until reboot (watchdog in flight, tumble, e-stop)
        self.lock_reason = ""
        self.tumbled = False
        self._ticks = 0
        self._tilted_s = 0.0
        self._upside_down_s = 0.0

    def tick(self, now_s: float, read_imu: Callable[[], ImuSample]) -> tuple[int, int, int, int]:
        """Run one 1 kHz tick; ``read_imu`` samples the IMU when the loop needs it."""
        n = self._ticks
        self._ticks = n + 1
        if n % 2:
            return self.motors
        self.imu = imu = read_imu()
        if n % 4 == 0:
            self._estimate(imu)
        self._supervise(CONTROL_DT_S)
        setpoint, self.watchdog = self.commander.current(now_s)
        if self.watchdog is Watchdog.STOP and any(self.motors):
            self.lock("watchdog: no setpoint for 2 s in flight")
        self.motors = self._control(setpoint, imu, n % 10 == 0)
        return self.motors

    def start_in_hover(
        self, thrust: float, trim: tuple[float, float] | None, now_s: float
    ) -> tuple[int, int, int, int]:
        """Air start: the thrust lock released and a level attitude setpoint (yaw rate 0,
        ``thrust`` 0..60000) stamped ``now_s``, as if a client had just sent it. The PID
        state is reset (integrators 0, as at a hand launch) unless ``trim`` (roll, pitch
        command units) preloads it. Returns the motor commands this tick would mix."""
        self.commander.thrust_locked = False
        self.commander.attitude(0.0, 0.0, 0.0, int(thrust), now_s)
        self.attitude.reset(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        roll, pitch = trim if trim is not None else (0.0, 0.0)
        if trim is not None:
            self.attitude.preload(roll, pitch)
        c = self.control
        c.thrust, c.roll, c.pitch, c.yaw = thrust, roll, pitch, 0.0
        self.motors = mix(thrust, roll, pitch, 0.0)
        return self.motors

    def lock(self, reason: str) -> None:
        """Stop the motors until reboot (or crash recovery, for a tumble)."""
        if not self.locked:
            self.locked, self.lock_reason = True, reason
        self.motors = (0, 0, 0, 0)

    def recover(self) -> bool:
        """Crash recovery: unlock a tumble once the drone is upright again."""
        if self.locked and self.tumbled and self.estimator.cos_tilt() > TUMBLE_TILT_COS:
            self.locked, self.tumbled, self.lock_reason = False, False, ""
            self._tilted_s = self._upside_down_s = 0.0
        return not self.locked

    def _estimate(self, imu: ImuSample) -> None:
        est = self.estimator
        est.update(imu, ESTIMATOR_DT_S)
        roll, pitch, yaw = quaternion_euler_deg(est.qw, est.qx, est.qy, est.qz)
        e = self.estimate
        e.roll, e.pitch, e.yaw = roll, -pitch, yaw  # legacy: nose up positive

    def _supervise(self, dt: float) -> None:
        """Tumble detection: over 60 deg for 1 s, or upside down for 0.1 s."""
        cos_tilt = self.estimator.cos_tilt()
        self._tilted_s = self._tilted_s + dt if cos_tilt < TUMBLE_TILT_COS else 0.0
        self._upside_down_s = self._upside_down_s + dt if cos_tilt < 0.0 else 0.0
        if self._tilted_s >= TUMBLE_TILT_S or self._upside_down_s >= UPSIDE_DOWN_S:
            self.tumbled = True
            self.lock("tumble")

    def _control(
        self, sp: Setpoint, imu: ImuSample, position_tick: bool
    ) -> tuple[int, int, int, int]:
        e, c = self.estimate, self.control
        if (
            self.locked
            or sp.mode in (Mode.IDLE, Mode.STOP)
            or (sp.mode is Mode.ATTITUDE and sp.thrust <= 0.0)
        ):
            self._idle(imu)
            return (0, 0, 0, 0)
        if sp.mode is Mode.HOVER:
            if position_tick:
                self.hover.update(
                    POSITION_DT_S,
                    sp.z,
                    sp.vx,
                    sp.vy,
                    e.z,
                    e.vx,
                    e.vy,
                    e.vz,
                    e.yaw,
                    self.watchdog is Watchdog.LEVEL,
                )
            roll_des, pitch_des, thrust = self.hover.roll, self.hover.pitch, self.hover.thrust
        else:
            self.hover.reset()
            roll_des, pitch_des, thrust = sp.roll, sp.pitch, sp.thrust
        c.yaw_des = wrap_deg(c.yaw_des + sp.yaw_rate * CONTROL_DT_S)
        c.roll_des, c.pitch_des, c.thrust = roll_des, pitch_des, thrust
        # Rates in the legacy convention: pitch rate nose-up positive is -gyro.y.
        c.roll, c.pitch, c.yaw = self.attitude.update(
            CONTROL_DT_S,
            e.roll,
            e.pitch,
            e.yaw,
            roll_des,
            pitch_des,
            c.yaw_des,
            imu.gx,
            -imu.gy,
            imu.gz,
        )
        return mix(thrust, c.roll, c.pitch, c.yaw)

    def _idle(self, imu: ImuSample) -> None:
        """Thrust 0: motors off, integrators reset, yaw target follows the heading."""
        e, c = self.estimate, self.control
        self.attitude.reset(e.roll, e.pitch, e.yaw, imu.gx, -imu.gy, imu.gz)
        self.hover.reset()
        c.thrust = c.roll = c.pitch = c.yaw = 0.0
        c.roll_des = c.pitch_des = 0.0
        c.yaw_des = e.yaw

    def supervisor_bits(self, flying: bool) -> int:
        """cflib's supervisor bitfield: can be armed, armed, auto armed, can fly, flying,
        tumbled, locked (bits 0..6). The Crazyflie 2.1 auto-arms."""
        bits = 0b0000111 if not self.locked else 0b0000110
        if not self.locked:
            bits |= 1 << 3
        if flying:
            bits |= 1 << 4
        if self.tumbled:
            bits |= 1 << 5
        if self.locked:
            bits |= 1 << 6
        return bits
