"""``VirtualCrazyflie``: physics + firmware + sensors + wind behind one stepping API.

This is the Python API for faster-than-real-time runs (Monte-Carlo evaluation) and the
model the UDP server runs in real time. Time is simulated: it starts at 0 and moves only
through :meth:`VirtualCrazyflie.step` / :meth:`VirtualCrazyflie.advance`; setpoints are
stamped with the current simulated time.

Setpoint methods mirror cflib's ``Commander`` exactly (same units and signs), so code
written against cflib drives the model unchanged:

- ``send_setpoint(roll, pitch, yawrate, thrust)``: degrees, deg/s, 0..65535. Roll > 0 rolls
  right; pitch > 0 pitches nose down (flies forward); yawrate > 0 turns clockwise (the
  firmware negates it). Thrust is locked until one setpoint with thrust 0.
- ``send_hover_setpoint(vx, vy, yawrate, z)``: body m/s, deg/s counter-clockwise, metres.

Log values (``log(name)``) use the firmware's names and units; ``stabilizer.pitch`` is in
the firmware's legacy convention (nose up positive), so a steady ``send_setpoint`` pitch of
+5 shows as ``stabilizer.pitch`` of -5. ``stateEstimate.z`` is the height of the centre of mass
(10 mm standing on the floor, like ``fogsim.z``); ``range.zrange`` is the range from the
frame's underside (0 standing). ``fogsim.*`` are ground-truth extras.
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterable

from fogpilot.sim.commander import MAX_THRUST
from fogpilot.sim.firmware import TICK_S, Firmware
from fogpilot.sim.params import CrazyflieParams, Payload
from fogpilot.sim.physics import QuadrotorPhysics, euler_deg
from fogpilot.sim.sensors import Battery, ImuModel, ImuNoise, ImuSample
from fogpilot.sim.tables import LogVariable, ParamVariable, log_variables, param_variables
from fogpilot.sim.wind import WindConfig, WindModel

_SLOW_EVERY = 10  # wind, position estimate, battery: 100 Hz
_DRIFT_EVERY = 100  # gyro bias random walk: 10 Hz


def _finite(*values: float) -> None:
    for value in values:
        if not math.isfinite(value):
            raise ValueError(f"setpoint value {value!r} is not finite")


class VirtualCrazyflie:
    """One simulated Crazyflie 2.1 with its stock firmware.

    ``seed`` fixes every random draw (IMU noise, turbulence, gusts, estimate noise), so a run
    is reproducible.

    Starting in the air (``start_z_m`` > 0, the height of the centre of mass in metres):

    - by default the rotors spin at the hover thrust of the loaded mass but the thrust
      lock holds, as after a boot: the drone falls until a client sends thrust 0 and then
      its thrust (a hand release);
    - ``start_hovering=True``: the thrust lock is already released and a level attitude
      setpoint (roll 0, pitch 0, yaw rate 0, thrust = hover command of the loaded mass,
      capped at 60000) is in place, stamped t = 0, so the drone hovers from the first tick.
      Keep streaming setpoints: the watchdog levels after 0.5 s and stops for good after
      2 s. The PID integrators start at zero (reset, as at a hand launch: a payload then
      has to be wound up, exactly as after take-off) and the motors at equal thrusts;
    - ``start_hovering=True, start_trimmed=True``: the integrators are preloaded with the
      static trim of the payload (rate integrators up to their limit, the attitude
      integrators for the rest, see ``AttitudeRateController.preload``) and the motors
      spin at the trimmed thrusts, so the drone starts in its steady hover.
    """

    def __init__(
        self,
        *,
        params: CrazyflieParams | None = None,
        payload: Payload | None = None,
        wind: WindConfig | None = None,
        seed: int = 0,
        imu_noise: ImuNoise | None = None,
        start_z_m: float = 0.0,
        position_noise_m: float = 0.002,
        velocity_noise_ms: float = 0.01,
        start_hovering: bool = False,
        start_trimmed: bool = False,
    ) -> None:
        self.params = params or CrazyflieParams()
        master = random.Random(seed)
        self.physics = QuadrotorPhysics(self.params, payload)
        self.firmware = Firmware()
        self.imu = ImuModel(random.Random(master.getrandbits(64)), imu_noise)
        self.wind = WindModel(wind or WindConfig(), random.Random(master.getrandbits(64)))
        self.battery = Battery(self.params)
        self._rng = random.Random(master.getrandbits(64))
        self._pos_noise, self._vel_noise = position_noise_m, velocity_noise_ms
        self.payload = payload
        self._ticks = 0
        self._wind_now = self.wind.last
        if (start_hovering or start_trimmed) and start_z_m <= 0.0:
            raise ValueError("start_hovering needs start_z_m > 0")
        if start_trimmed and not start_hovering:
            raise ValueError("start_trimmed needs start_hovering")
        if start_z_m > 0.0:
            self._start_in_air(start_z_m, start_hovering, start_trimmed)
        self._logs = log_variables(self)
        self._params = param_variables(self)

    def _start_in_air(self, z_m: float, hovering: bool, trimmed: bool) -> None:
        phys = self.physics
        thrust = min(MAX_THRUST, round(self.params.hover_command(phys.mass.mass_kg)))
        trim = self.params.trim_commands(phys.mass) if trimmed else None
        motors = (thrust, thrust, thrust, thrust)
        if hovering:
            motors = self.firmware.start_in_hover(float(thrust), trim, self.time_s)
        phys.spin_up(z_m, motors)

    # --- time -----------------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        """Simulated seconds since boot (a multiple of the 1 ms firmware tick)."""
        return self._ticks * TICK_S

    def step(self, dt_s: float) -> None:
        """Advance ``dt_s`` seconds (rounded to whole 1 ms ticks)."""
        self.advance(self.time_s + dt_s)

    def advance(self, until_s: float) -> None:
        """Run ticks until simulated time reaches ``until_s`` (no-op if already past)."""
        target = int(until_s / TICK_S + 1e-6)
        tick = self._tick
        while self._ticks < target:
            tick()

    def _tick(self) -> None:
        n = self._ticks
        now = n * TICK_S
        phys = self.physics
        if n % _SLOW_EVERY == 0:
            self._slow_update(now, n)
        motors = self.firmware.tick(now, self._read_imu)
        phys.step(TICK_S, motors, self._wind_now)
        self._ticks = n + 1

    def _slow_update(self, now: float, n: int) -> None:
        s = self.physics.state
        self._wind_now = self.wind.sample(now)
        dt = _SLOW_EVERY * TICK_S
        self.battery.update(dt, (s.f1, s.f2, s.f3, s.f4))
        if n % _DRIFT_EVERY == 0:
            self.imu.drift(_DRIFT_EVERY * TICK_S)
        g, e = self._rng.gauss, self.firmware.estimate
        pn, vn = self._pos_noise, self._vel_noise
        # The estimate follows the CoM (as fogsim.z), so truth and estimate share a datum;
        # standing on the floor that reads the CoM height (10 mm for the bare drone).
        e.x, e.y, e.z = s.x + pn * g(0.0, 1.0), s.y + pn * g(0.0, 1.0), s.z + pn * g(0.0, 1.0)
        e.vx = s.vx + vn * g(0.0, 1.0)
        e.vy = s.vy + vn * g(0.0, 1.0)
        e.vz = s.vz + vn * g(0.0, 1.0)

    def _read_imu(self) -> ImuSample:
        s, f = self.physics.state, self.physics.specific_force
        return self.imu.read(s.wx, s.wy, s.wz, f.x, f.y, f.z)

    # --- commands (cflib Commander semantics) ---------------------------------------------
    def send_setpoint(self, roll: float, pitch: float, yawrate: float, thrust: int) -> None:
        """cflib ``send_setpoint``: deg, deg (> 0 nose down), deg/s (> 0 clockwise), 0..65535."""
        _finite(roll, pitch, yawrate)
        if not 0 <= thrust <= 0xFFFF:
            raise ValueError("thrust must be 0..65535")
        # cflib negates pitch on the wire; the firmware decodes the wire value.
        self.firmware.commander.attitude(roll, -pitch, yawrate, int(thrust), self.time_s)

    def send_hover_setpoint(self, vx: float, vy: float, yawrate: float, zdistance: float) -> None:
        """cflib ``send_hover_setpoint``: body m/s, deg/s (> 0 counter-clockwise), metres."""
        _finite(vx, vy, yawrate, zdistance)
        self.firmware.commander.hover(vx, vy, yawrate, zdistance, self.time_s)

    def send_stop_setpoint(self) -> None:
        self.firmware.commander.stop(self.time_s)

    def send_notify_setpoint_stop(self, remain_valid_milliseconds: int = 0) -> None:
        self.firmware.commander.notify_stop(remain_valid_milliseconds, self.time_s)

    def emergency_stop(self) -> None:
        self.firmware.lock("emergency stop")

    def set_payload(self, payload: Payload | None) -> None:
        """Attach, change or (None) drop the payload mid-run."""
        self.payload = payload
        self.physics.set_payload(payload)

    # --- observation ----------------------------------------------------------------------
    def log(self, name: str) -> float:
        """Current value of a log variable, e.g. ``log("stabilizer.roll")``."""
        return self._logs[name].get()

    def log_values(self, names: Iterable[str]) -> dict[str, float]:
        return {name: self._logs[name].get() for name in names}

    @property
    def log_table(self) -> dict[str, LogVariable]:
        """Every log variable by name, in TOC order."""
        return self._logs

    @property
    def param_table(self) -> dict[str, ParamVariable]:
        """Every parameter by name, in TOC order."""
        return self._params

    def param(self, name: str) -> float:
        return self._params[name].get()

    def set_param(self, name: str, value: float) -> None:
        """Write a parameter (raises KeyError if unknown, PermissionError if read-only)."""
        var = self._params[name]
        if var.set is None:
            raise PermissionError(f"{name} is read-only")
        var.set(value)

    @property
    def true_attitude_deg(self) -> tuple[float, float, float]:
        """True (roll, pitch, yaw) in the legacy log convention (pitch > 0 nose up)."""
        roll, pitch, yaw = euler_deg(self.physics.state)
        return roll, -pitch, yaw

    @property
    def tilt_deg(self) -> float:
        """True angle between body z and world z."""
        s = self.physics.state
        cos_tilt = 1.0 - 2.0 * (s.qx * s.qx + s.qy * s.qy)
        return math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))

    @property
    def flying(self) -> bool:
        return not self.physics.state.on_ground and any(self.firmware.motors)

    @property
    def locked(self) -> bool:
        """Motors stopped for good (watchdog in flight, tumble, emergency stop)."""
        return self.firmware.locked
