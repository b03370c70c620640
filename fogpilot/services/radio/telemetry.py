"""Log blocks for the Telemetry message and the merging of their samples.

The firmware streams each log block as its own packet (at most 26 bytes of values), so the
variables are split over several blocks at the same period. Blocks tick on their own
phases, so samples are merged by *round*: a Telemetry goes out once every block has
delivered since the last one. A block that delivers twice before the round completes
(a packet of another block was lost) closes the round early with what arrived, so the
output rate follows the firmware's period whatever is lost.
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


@dataclass(frozen=True)
class LogVar:
    """One TOC variable to log: ``group.name`` and its stored type."""

    name: str
    ctype: str

    @property
    def size(self) -> int:
        return TYPE_SIZES[self.ctype]


def plan_blocks(toc: Mapping[str, str], max_bytes: int = MAX_BLOCK_BYTES) -> list[list[LogVar]]:
    """Split the Telemetry variables present in ``toc`` (name -> ctype) into log blocks.

    The attitude block comes first; the rest are packed first-fit in declaration order,
    each block at most ``max_bytes`` of values. Variables absent from the TOC are skipped.
    """
    missing = [name for name in REQUIRED if name not in toc]
    if missing:
        raise TelemetryPlanError(f"log TOC lacks {', '.join(missing)}")
    blocks: list[list[LogVar]] = []
    sizes: list[int] = []
    for name in FIELD_OF:
        ctype = toc.get(name)
        if ctype is None or ctype not in TYPE_SIZES:
            continue
        var = LogVar(name, ctype)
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
    """Merges the samples of ``n_blocks`` log blocks into one Telemetry per round."""

    def __init__(self, uav: str, n_blocks: int) -> None:
        if n_blocks < 1:
            raise ValueError("need at least one block")
        self.uav = uav
        self.n_blocks = n_blocks
        self.seq = 0
        self.invalid = 0  # rounds that could not make a valid Telemetry
        self._round: dict[int, Mapping[str, float]] = {}
        self._drone_ms: int | None = None

    def add(
        self, block: int, drone_ms: int, values: Mapping[str, float], stamp_ns: int | None = None
    ) -> list[Telemetry]:
        """Take one block sample (``drone_ms`` firmware ms); return the messages completed."""
        out: list[Telemetry] = []
        if block in self._round:
            out.extend(self._flush(stamp_ns))
        self._round[block] = values
        if block == 0:
            self._drone_ms = drone_ms
        if len(self._round) >= self.n_blocks:
            out.extend(self._flush(stamp_ns))
        return out

    def _flush(self, stamp_ns: int | None) -> list[Telemetry]:
        merged: dict[str, float] = {}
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
