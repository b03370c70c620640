"""Log blocks for the Telemetry message and the merging of their samples.

The firmware streams each log block as its own packet (at most 26 bytes of values), so the
variables are split over several blocks at the same period. Blocks tick on their own
phases, so samples are merged by *round*: a Telemetry goes out once every block has
delivered since the last one. A block that delivers twice before the round completes
(a packet of another block was lost) closes the round early with what arrived, so the
output rate follows the firmware's period whatever is lost.

Two layouts (``--telemetry``):

  float  every variable fetched as stored (floats), all at the log period: 4 packets per
         10 ms from the virtual Crazyflie.
  dense  (default) what the stabilizer filters at 100 Hz in 2 packets per 10 ms: roll,
         pitch, yaw, thrust, z, vz as float; gyro, the rate/attitude integrals, vx, vy
         fetched as FP16 (log type 8, a firmware feature: 11 significant bits, e.g.
         0.06 deg/s at 100 deg/s of gyro, 8 units of the 16,650 integral limit) and the
         four motor commands as stored (uint16); x, y, vbat, the yaw integral and acc in a
         slow block every 100 ms. A slow value is carried in every Telemetry until the
         next one arrives (at most one slow period old; absent only until the first, up
         to 100 ms after a connect), so consumers see the same fields as before.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from fogpilot.schemas import Telemetry

MAX_BLOCK_BYTES = 26  # values per log packet (CRTP payload 30 - block id - u24 timestamp)

# Log type name (cflib LogTocElement.ctype) -> size in bytes.
TYPE_SIZES: dict[str, int] = {
    "uint8_t": 1,
    "uint16_t": 2,
    "uint32_t": 4,
    "int8_t": 1,
    "int16_t": 2,
    "int32_t": 4,
    "float": 4,
    "FP16": 2,
}

# TOC variable -> Telemetry field, in the order they are packed into blocks.
REQUIRED: dict[str, str] = {
    "stabilizer.roll": "roll",
    "stabilizer.pitch": "pitch",
    "stabilizer.yaw": "yaw",
    "stabilizer.thrust": "thrust",
}
OPTIONAL: dict[str, str] = {
    "stateEstimate.z": "z",
    "stateEstimate.vz": "vz",
    "stateEstimate.x": "x",
    "stateEstimate.y": "y",
    "stateEstimate.vx": "vx",
    "stateEstimate.vy": "vy",
    "pm.vbat": "vbat",
    "gyro.x": "gyro_x",
    "gyro.y": "gyro_y",
    "gyro.z": "gyro_z",
    "acc.x": "acc_x",
    "acc.y": "acc_y",
    "acc.z": "acc_z",
    "pid_rate.roll_outI": "rate_roll_outi",
    "pid_rate.pitch_outI": "rate_pitch_outi",
    "pid_rate.yaw_outI": "rate_yaw_outi",
    "pid_attitude.roll_outI": "att_roll_outi",
    "pid_attitude.pitch_outI": "att_pitch_outi",
    "motor.m1": "m1",
    "motor.m2": "m2",
    "motor.m3": "m3",
    "motor.m4": "m4",
}
FIELD_OF: dict[str, str] = {**REQUIRED, **OPTIONAL}
# Upper bounds of the schema; the drone may log slightly outside them (e.g. motor ramps).
_BOUNDED = {"thrust": 65535.0, "vbat": 10.0, "m1": 65535.0, "m2": 65535.0}
_BOUNDED.update({"m3": 65535.0, "m4": 65535.0})


class TelemetryPlanError(ValueError):
    """The drone's log TOC lacks what a Telemetry message cannot do without."""


# Dense layout: fetched as float / as FP16 at the log period, and at the slow period.
DENSE_FLOAT = (
    "stabilizer.roll",
    "stabilizer.pitch",
    "stabilizer.yaw",
    "stabilizer.thrust",
    "stateEstimate.z",
    "stateEstimate.vz",
)
DENSE_FP16 = (
    "gyro.x",
    "gyro.y",
    "gyro.z",
    "pid_rate.roll_outI",
    "pid_rate.pitch_outI",
    "pid_attitude.roll_outI",
    "pid_attitude.pitch_outI",
    "stateEstimate.vx",
    "stateEstimate.vy",
    "motor.m1",  # integers: fetched as stored, exact (landed / motors-off checks)
    "motor.m2",
    "motor.m3",
    "motor.m4",
)
SLOW_FP16 = ("pm.vbat", "pid_rate.yaw_outI", "acc.x", "acc.y", "acc.z")  # others as stored
LAYOUTS = ("dense", "float")
_FLOATS = {"float", "FP16"}


@dataclass(frozen=True)
class LogVar:
    """One TOC variable to log: ``group.name``, its stored type and the type to fetch it
    as (the stored type unless ``fetch`` names another; the firmware converts)."""

    name: str
    ctype: str
    fetch: str | None = None

    @property
    def fetch_as(self) -> str:
        return self.fetch or self.ctype

    @property
    def size(self) -> int:
        return TYPE_SIZES[self.fetch_as]


@dataclass(frozen=True)
class TelemetryPlan:
    """Log blocks at the log period (``fast``; they make a Telemetry round) and at the slow
    period (``slow``; their latest values ride along)."""

    fast: list[list[LogVar]]
    slow: list[list[LogVar]]

    @property
    def packets_per_period(self) -> int:
        return len(self.fast)


def plan_blocks(toc: Mapping[str, str], max_bytes: int = MAX_BLOCK_BYTES) -> list[list[LogVar]]:
    """Split the Telemetry variables present in ``toc`` (name -> ctype) into log blocks.

    The attitude block comes first; the rest are packed first-fit in declaration order,
    each block at most ``max_bytes`` of values. Variables absent from the TOC are skipped.
    """
    _require(toc)
    return _pack([LogVar(n, toc[n]) for n in FIELD_OF if toc.get(n) in TYPE_SIZES], max_bytes)


def plan_telemetry(toc: Mapping[str, str], layout: str = "dense") -> TelemetryPlan:
    """The log blocks of ``layout`` (see the module doc) for the variables in ``toc``.

    Only float variables are fetched as FP16; a variable of the dense lists that the TOC
    stores as an integer is fetched as stored. Variables absent from the TOC are skipped.
    """
    if layout == "float":
        return TelemetryPlan(plan_blocks(toc), [])
    if layout != "dense":
        raise ValueError(f"unknown telemetry layout {layout!r}")
    _require(toc)

    def var(name: str, fp16: bool) -> LogVar | None:
        ctype = toc.get(name)
        if ctype not in TYPE_SIZES:
            return None
        return LogVar(name, ctype, "FP16" if fp16 and ctype in _FLOATS else None)

    fast = [var(n, False) for n in DENSE_FLOAT] + [var(n, True) for n in DENSE_FP16]
    listed = set(DENSE_FLOAT) | set(DENSE_FP16)
    slow = [var(n, n in SLOW_FP16) for n in FIELD_OF if n not in listed]
    return TelemetryPlan(
        _pack([v for v in fast if v is not None]), _pack([v for v in slow if v is not None])
    )


def _require(toc: Mapping[str, str]) -> None:
    missing = [name for name in REQUIRED if name not in toc]
    if missing:
        raise TelemetryPlanError(f"log TOC lacks {', '.join(missing)}")


def _pack(variables: list[LogVar], max_bytes: int = MAX_BLOCK_BYTES) -> list[list[LogVar]]:
    blocks: list[list[LogVar]] = []
    sizes: list[int] = []
    for var in variables:
        slot = next((i for i, used in enumerate(sizes) if used + var.size <= max_bytes), None)
        if slot is None:
            blocks.append([])
            sizes.append(0)
            slot = len(blocks) - 1
        blocks[slot].append(var)
        sizes[slot] += var.size
    return blocks


def _wrap_deg(angle: float) -> float:
    """Wrap to (-180, 180] deg."""
    wrapped = math.fmod(angle, 360.0)
    if wrapped > 180.0:
        wrapped -= 360.0
    elif wrapped <= -180.0:
        wrapped += 360.0
    return wrapped


def sanitize(values: Mapping[str, float]) -> dict[str, float] | None:
    """Telemetry fields from raw log values (TOC names): wrapped, clipped, finite only.

    Returns None when a required field is missing or not finite.
    """
    fields: dict[str, float] = {}
    for name, raw in values.items():
        field = FIELD_OF.get(name)
        value = float(raw)
        if field is None or not math.isfinite(value):
            continue
        if field in ("roll", "pitch", "yaw"):
            value = _wrap_deg(value)
        elif field in _BOUNDED:
            value = max(0.0, min(_BOUNDED[field], value))
        fields[field] = value
    if any(field not in fields for field in REQUIRED.values()):
        return None
    return fields


class TelemetryMerger:
    """Merges the samples of ``n_blocks`` log blocks into one Telemetry per round; blocks
    ``n_blocks`` .. ``n_blocks + n_slow - 1`` are slow: their latest values join every
    round without taking part in it."""

    def __init__(self, uav: str, n_blocks: int, n_slow: int = 0) -> None:
        if n_blocks < 1:
            raise ValueError("need at least one block")
        self.uav = uav
        self.n_blocks = n_blocks
        self.n_slow = n_slow
        self.seq = 0
        self.invalid = 0  # rounds that could not make a valid Telemetry
        self._round: dict[int, Mapping[str, float]] = {}
        self._slow: dict[str, float] = {}
        self._drone_ms: int | None = None

    def add(
        self, block: int, drone_ms: int, values: Mapping[str, float], stamp_ns: int | None = None
    ) -> list[Telemetry]:
        """Take one block sample (``drone_ms`` firmware ms); return the messages completed."""
        out: list[Telemetry] = []
        if block >= self.n_blocks:
            self._slow.update(values)
            return out
        if block in self._round:
            out.extend(self._flush(stamp_ns))
        self._round[block] = values
        if block == 0:
            self._drone_ms = drone_ms
        if len(self._round) >= self.n_blocks:
            out.extend(self._flush(stamp_ns))
        return out

    def _flush(self, stamp_ns: int | None) -> list[Telemetry]:
        merged: dict[str, float] = dict(self._slow)
        for values in self._round.values():
            merged.update(values)
        self._round = {}
        fields = sanitize(merged)
        if fields is None:
            self.invalid += 1
            return []
        message = self._build(fields, time.time_ns() if stamp_ns is None else stamp_ns)
        return [] if message is None else [message]

    def _build(self, fields: dict[str, float], stamp_ns: int) -> Telemetry | None:
        extra: dict[str, Any] = {}
        if self._drone_ms is not None and self._drone_ms >= 0:
            extra["drone_ms"] = self._drone_ms
        try:
            message = Telemetry.model_validate(
                {"uav": self.uav, "seq": self.seq + 1, "stamp_ns": stamp_ns, **fields, **extra}
            )
        except ValidationError:
            self.invalid += 1
            return None
        self.seq += 1
        return message
