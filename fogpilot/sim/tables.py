"""The log and parameter tables of the virtual Crazyflie: names, C types, accessors.

Names, units and types follow the firmware (``stabilizer.roll`` float deg, ``pm.vbat`` float
V, ``motor.m1`` uint16 command units, ...). The order of each dict is the TOC order.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from fogpilot.sim.pid import Pid

if TYPE_CHECKING:
    from fogpilot.sim.vehicle import VirtualCrazyflie

Getter = Callable[[], float]
Setter = Callable[[float], None]


@dataclass(frozen=True, slots=True)
class LogVariable:
    """A loggable value: C type name (``float``, ``uint16_t``, ...) and a getter."""

    ctype: str
    get: Getter


@dataclass(frozen=True, slots=True)
class ParamVariable:
    """A parameter: C type name, getter and setter (None: read-only)."""

    ctype: str
    get: Getter
    set: Setter | None


def log_variables(v: VirtualCrazyflie) -> dict[str, LogVariable]:
    """Every log variable of ``v`` by full name."""
    fw, phys = v.firmware, v.physics
    est, ctl, imu = fw.estimate, fw.control, fw

    def f(get: Getter) -> LogVariable:
        return LogVariable("float", get)

    table: dict[str, LogVariable] = {
        "stabilizer.roll": f(lambda: est.roll),
        "stabilizer.pitch": f(lambda: est.pitch),
        "stabilizer.yaw": f(lambda: est.yaw),
        "stabilizer.thrust": f(lambda: ctl.thrust),
        "stateEstimate.x": f(lambda: est.x),
        "stateEstimate.y": f(lambda: est.y),
        "stateEstimate.z": f(lambda: est.z),
        "stateEstimate.vx": f(lambda: est.vx),
        "stateEstimate.vy": f(lambda: est.vy),
        "stateEstimate.vz": f(lambda: est.vz),
        "stateEstimate.roll": f(lambda: est.roll),
        "stateEstimate.pitch": f(lambda: est.pitch),
        "stateEstimate.yaw": f(lambda: est.yaw),
        "gyro.x": f(lambda: imu.imu.gx),
        "gyro.y": f(lambda: imu.imu.gy),
        "gyro.z": f(lambda: imu.imu.gz),
        "acc.x": f(lambda: imu.imu.ax),
        "acc.y": f(lambda: imu.imu.ay),
        "acc.z": f(lambda: imu.imu.az),
        "pm.vbat": f(lambda: v.battery.voltage_v),
        "pm.batteryLevel": LogVariable("uint8_t", lambda: v.battery.level_percent),
        "pm.state": LogVariable("int8_t", lambda: 0.0),
    }
    for group, pids in (
        ("pid_attitude", ("roll", "pitch", "yaw")),
        ("pid_rate", ("roll", "pitch", "yaw")),
    ):
        for axis in pids:
            pid = fw.attitude.pids()[f"{group}.{axis}"]
            table.update(_pid_logs(f"{group}.{axis}", pid))
    for i in range(4):
        table[f"motor.m{i + 1}"] = LogVariable("uint16_t", _motor_getter(v, i))
    table.update(
        {
            "controller.cmd_thrust": f(lambda: ctl.thrust),
            "controller.cmd_roll": f(lambda: ctl.roll),
            "controller.cmd_pitch": f(lambda: ctl.pitch),
            "controller.cmd_yaw": f(lambda: ctl.yaw),
            "controller.roll": f(lambda: ctl.roll_des),
            "controller.pitch": f(lambda: ctl.pitch_des),
            "controller.yaw": f(lambda: ctl.yaw_des),
            "controller.rollRate": f(lambda: fw.attitude.rate_roll_desired),
            "controller.pitchRate": f(lambda: fw.attitude.rate_pitch_desired),
            "controller.yawRate": f(lambda: fw.attitude.rate_yaw_desired),
            "range.zrange": LogVariable(
                "uint16_t", lambda: max(0.0, phys.deck_height_m()) * 1000.0
            ),
            "supervisor.info": LogVariable("uint16_t", lambda: float(fw.supervisor_bits(v.flying))),
        }
    )
    table.update(_truth_logs(v))
    return table


def _pid_logs(prefix: str, pid: Pid) -> dict[str, LogVariable]:
    return {
        f"{prefix}_outP": LogVariable("float", lambda: pid.out_p),
        f"{prefix}_outI": LogVariable("float", lambda: pid.out_i),
        f"{prefix}_outD": LogVariable("float", lambda: pid.out_d),
    }


def _motor_getter(v: VirtualCrazyflie, index: int) -> Getter:
    return lambda: float(v.firmware.motors[index])


def _truth_logs(v: VirtualCrazyflie) -> dict[str, LogVariable]:
    """Ground truth the real drone cannot tell: for evaluating estimators and controllers."""
    st = v.physics.state

    def f(get: Getter) -> LogVariable:
        return LogVariable("float", get)

    return {
        "fogsim.x": f(lambda: st.x),
        "fogsim.y": f(lambda: st.y),
        "fogsim.z": f(lambda: st.z),
        "fogsim.vx": f(lambda: st.vx),
        "fogsim.vy": f(lambda: st.vy),
        "fogsim.vz": f(lambda: st.vz),
        "fogsim.roll": f(lambda: v.true_attitude_deg[0]),
        "fogsim.pitch": f(lambda: v.true_attitude_deg[1]),
        "fogsim.yaw": f(lambda: v.true_attitude_deg[2]),
        "fogsim.windX": f(lambda: v.wind.last[0]),
        "fogsim.windY": f(lambda: v.wind.last[1]),
        "fogsim.windZ": f(lambda: v.wind.last[2]),
        "fogsim.locked": LogVariable("uint8_t", lambda: float(v.firmware.locked)),
    }


def _gain_params(prefix: str, pid: Pid, names: tuple[str, str, str]) -> dict[str, ParamVariable]:
    out: dict[str, ParamVariable] = {}
    for attr, name in zip(("kp", "ki", "kd"), names, strict=True):
        out[f"{prefix}{name}"] = ParamVariable(
            "float", _attr_getter(pid, attr), _attr_setter(pid, attr)
        )
    return out


def _attr_getter(obj: object, attr: str) -> Getter:
    return lambda: float(getattr(obj, attr))


def _attr_setter(obj: object, attr: str) -> Setter:
    def set_value(value: float) -> None:
        setattr(obj, attr, float(value))

    return set_value


def param_variables(v: VirtualCrazyflie) -> dict[str, ParamVariable]:
    """Every parameter of ``v`` by full name; gains write straight into the PIDs."""
    fw = v.firmware
    table: dict[str, ParamVariable] = {}
    for full, pid in fw.attitude.pids().items():
        group, axis = full.split(".")
        table.update(_gain_params(f"{group}.{axis}_", pid, ("kp", "ki", "kd")))
    hover = fw.hover
    table.update(_gain_params("posCtlPid.z", hover.z, ("Kp", "Ki", "Kd")))
    table.update(_gain_params("velCtlPid.vz", hover.vz, ("Kp", "Ki", "Kd")))
    table.update(_gain_params("velCtlPid.vx", hover.vx, ("Kp", "Ki", "Kd")))
    table.update(_gain_params("velCtlPid.vy", hover.vy, ("Kp", "Ki", "Kd")))

    def set_base(value: float) -> None:
        hover.thrust_base = max(0.0, min(60000.0, float(value)))

    def set_stop(value: float) -> None:
        if value:
            fw.lock("stabilizer.stop")

    table.update(
        {
            "posCtlPid.thrustBase": ParamVariable("uint32_t", lambda: hover.thrust_base, set_base),
            "stabilizer.stop": ParamVariable("uint8_t", lambda: float(fw.locked), set_stop),
            "stabilizer.controller": ParamVariable("uint8_t", lambda: 1.0, None),  # PID
            "stabilizer.estimator": ParamVariable("uint8_t", lambda: 1.0, None),  # complementary
            "deck.bcFlow2": ParamVariable("uint8_t", lambda: 1.0, None),  # height is reported
            "commander.enHighLevel": ParamVariable("uint8_t", lambda: 0.0, None),
        }
    )
    return table
