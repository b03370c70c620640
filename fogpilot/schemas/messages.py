"""Message models. Every numeric field states its unit; frames follow the Crazyflie firmware.

Rules (DESIGN.md): frozen, no extra fields, no NaN/inf, strict types (a string is never
coerced into a number, a bool never into an int). The fields that outside tools rely on
come first and are required; every other field is optional with a default so a hand-built
message carrying only the contract fields plus ``v`` is accepted.
"""

from __future__ import annotations

from typing import Annotated, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, model_validator

Gesture = Literal["none", "up", "down", "left", "right"]
GESTURES: tuple[Gesture, ...] = ("none", "up", "down", "left", "right")
Action = Literal["arm", "takeoff", "land", "stop", "disarm"]
ACTIONS: tuple[Action, ...] = ("arm", "takeoff", "land", "stop", "disarm")

# An id sits in one key chunk: no '/', no wildcard characters, no '$' or '?', bounded length.
Ident = Annotated[str, Field(pattern=r"^[A-Za-z0-9_-]{1,32}$")]
Seq = Annotated[int, Field(ge=0, le=2**63 - 1)]
StampNs = Annotated[int, Field(ge=0, le=2**63 - 1)]  # ns since the Unix epoch
Angle = Annotated[float, Field(ge=-180.0, le=180.0)]  # deg
Tilt = Annotated[float, Field(ge=-90.0, le=90.0)]  # deg
Thrust = Annotated[int, Field(ge=0, le=65535)]  # firmware thrust units, 0..65535
Text = Annotated[str, Field(max_length=200)]

MAX_FRAME_SIDE = 4096  # px
MAX_FRAME_BYTES = MAX_FRAME_SIDE * MAX_FRAME_SIDE * 3


class Message(BaseModel):
    """Base of every wire message."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)

    seq: Seq
    stamp_ns: StampNs


class Frame(Message):
    """One camera image. ``stamp_ns`` is the capture time."""

    cam: Ident
    width: Annotated[int, Field(ge=1, le=MAX_FRAME_SIDE)]  # px
    height: Annotated[int, Field(ge=1, le=MAX_FRAME_SIDE)]  # px
    encoding: Literal["jpeg", "bgr8"]
    data: Annotated[bytes, Field(min_length=1, max_length=MAX_FRAME_BYTES)]

    @model_validator(mode="after")
    def _data_matches_size(self) -> Self:
        if self.encoding == "bgr8" and len(self.data) != self.width * self.height * 3:
            raise ValueError("bgr8 data length must be width*height*3")
        if self.encoding == "jpeg" and not self.data.startswith(b"\xff\xd8"):
            raise ValueError("jpeg data must start with the SOI marker")
        return self


class Detection(Message):
    """Per-frame glove detection. Coordinates are image pixels, x right, y down."""

    cam: Ident
    frame_seq: Seq = 0
    frame_stamp_ns: StampNs = 0  # capture time of the analysed frame
    found: bool = False
    x: Annotated[float, Field(ge=-1.0, le=MAX_FRAME_SIDE)] = -1.0  # px, glove centroid
    y: Annotated[float, Field(ge=-1.0, le=MAX_FRAME_SIDE)] = -1.0  # px
    area: Annotated[float, Field(ge=0.0)] = 0.0  # px^2
    raw: Gesture = "none"  # per-frame motion direction
    score: Annotated[float, Field(ge=0.0, le=1.0)] = 0.0  # confidence of ``found``
    latency_ms: Annotated[float, Field(ge=0.0, le=1e6)] = 0.0  # capture -> detection


class GestureCommand(Message):
    """Debounced gesture for one drone, on change and as a >= 3 Hz heartbeat."""

    uav: Ident
    cam: Ident
    gesture: Gesture
    confidence: Annotated[float, Field(ge=0.0, le=1.0)] = 1.0
    origin_stamp_ns: StampNs = 0  # capture time of the frame that confirmed it (0: unknown)
    heartbeat: bool = False  # True when this repeats an unchanged command


class Control(Message):
    """Operator command for one drone."""

    uav: Ident
    action: Action
    height: Annotated[float, Field(ge=0.1, le=3.0)] | None = None  # m, take-off target
    source: Text = ""


class Setpoint(Message):
    """Attitude setpoint as cflib ``send_setpoint`` takes it (firmware frame).

    ``kind="hover"`` asks the radio for a hover setpoint (vx, vy in m/s, z in m, yawrate);
    ``kind="stop"`` for a stop setpoint. The attitude fields are still present.
    """

    uav: Ident
    roll: Tilt  # deg
    pitch: Tilt  # deg
    yawrate: Annotated[float, Field(ge=-720.0, le=720.0)]  # deg/s
    thrust: Thrust  # 0..65535
    kind: Literal["attitude", "hover", "stop"] = "attitude"
    vx: Annotated[float, Field(ge=-2.0, le=2.0)] = 0.0  # m/s, hover only
    vy: Annotated[float, Field(ge=-2.0, le=2.0)] = 0.0  # m/s, hover only
    z: Annotated[float, Field(ge=0.0, le=3.0)] | None = None  # m, hover only
    origin_stamp_ns: StampNs = 0  # capture time of the gesture behind it (0: none)

    @model_validator(mode="after")
    def _hover_has_height(self) -> Self:
        if self.kind == "hover" and self.z is None:
            raise ValueError("a hover setpoint needs z")
        return self


OptFloat = float | None


class Telemetry(Message):
    """Merged log blocks of one period. ``stamp_ns`` is the receipt time at the radio."""

    uav: Ident
    roll: Angle  # deg, stabilizer.roll
    pitch: Angle  # deg, stabilizer.pitch
    yaw: Angle  # deg, stabilizer.yaw, wrapped to (-180, 180]
    thrust: Annotated[float, Field(ge=0.0, le=65535.0)]  # stabilizer.thrust, 0..65535
    drone_ms: Annotated[int, Field(ge=0)] | None = None  # ms, firmware log timestamp
    x: OptFloat = None  # m, stateEstimate.x
    y: OptFloat = None  # m
    z: OptFloat = None  # m, stateEstimate.z
    vx: OptFloat = None  # m/s
    vy: OptFloat = None  # m/s
    vz: OptFloat = None  # m/s
    vbat: Annotated[float, Field(ge=0.0, le=10.0)] | None = None  # V, pm.vbat
    gyro_x: OptFloat = None  # deg/s
    gyro_y: OptFloat = None  # deg/s
    gyro_z: OptFloat = None  # deg/s
    acc_x: OptFloat = None  # g
    acc_y: OptFloat = None  # g
    acc_z: OptFloat = None  # g
    rate_roll_outi: OptFloat = None  # motor units, pid_rate.roll_outI
    rate_pitch_outi: OptFloat = None  # motor units, pid_rate.pitch_outI
    rate_yaw_outi: OptFloat = None  # motor units, pid_rate.yaw_outI
    att_roll_outi: OptFloat = None  # deg/s, pid_attitude.roll_outI
    att_pitch_outi: OptFloat = None  # deg/s, pid_attitude.pitch_outI
    m1: Annotated[float, Field(ge=0.0, le=65535.0)] | None = None  # motor command units
    m2: Annotated[float, Field(ge=0.0, le=65535.0)] | None = None
    m3: Annotated[float, Field(ge=0.0, le=65535.0)] | None = None
    m4: Annotated[float, Field(ge=0.0, le=65535.0)] | None = None


ParamName = Annotated[str, Field(pattern=r"^[A-Za-z0-9_]{1,30}\.[A-Za-z0-9_]{1,30}$")]


class ParamUpdate(Message):
    """Request to set one firmware parameter (``group.name``)."""

    uav: Ident
    name: ParamName
    value: Annotated[float, Field(ge=-1e9, le=1e9)]
    reason: Text = ""


class ParamResult(Message):
    """The radio's answer to a ParamUpdate (``applied`` is what the drone echoed)."""

    uav: Ident
    name: ParamName
    requested: Annotated[float, Field(ge=-1e9, le=1e9)]
    ok: bool
    applied: Annotated[float, Field(ge=-1e9, le=1e9)] | None = None
    error: Text = ""
    request_seq: Seq = 0


class LinkStatus(Message):
    """State of the radio link to one drone."""

    uav: Ident
    state: Literal["connecting", "connected", "lost", "closed"]
    uri: Text = ""
    reason: Text = ""
    quality: Annotated[float, Field(ge=0.0, le=100.0)] | None = None  # %, cflib link quality
    failsafe: Literal["none", "level", "descend", "stopped"] = "none"
    setpoint_age_ms: Annotated[float, Field(ge=0.0)] | None = None  # ms since last setpoint


class StabilizerState(Message):
    """What the fog stabilizer believes and intends, at 10 Hz."""

    uav: Ident
    flight: Literal["idle", "armed", "takeoff", "flying", "landing", "stopped"] = "idle"
    correction: Literal["off", "paper", "trim"] = "trim"
    roll: Angle = 0.0  # deg, filtered
    pitch: Angle = 0.0  # deg, filtered
    yaw: Angle = 0.0  # deg, filtered, wrapped
    trim_roll: Tilt = 0.0  # deg, estimated attitude trim
    trim_pitch: Tilt = 0.0  # deg
    z: OptFloat = None  # m, filtered altitude
    z_target: OptFloat = None  # m
    yaw_target: Angle | None = None  # deg
    gesture: Gesture = "none"
    envelope_hits: Annotated[int, Field(ge=0)] = 0
    telemetry_age_ms: Annotated[float, Field(ge=0.0)] | None = None
    gesture_age_ms: Annotated[float, Field(ge=0.0)] | None = None
    reason: Text = ""


class LatencySummary(BaseModel):
    """Percentiles of one latency series over the last reporting window, in ms."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)

    count: Annotated[int, Field(ge=0)]
    p50: Annotated[float, Field(ge=0.0)]  # ms
    p99: Annotated[float, Field(ge=0.0)]  # ms
    max: Annotated[float, Field(ge=0.0)]  # ms


Counters = dict[Annotated[str, Field(max_length=80)], Annotated[int, Field(ge=0)]]


class ServiceStats(Message):
    """Counters of one service instance since start, published at 1 Hz."""

    service: Ident
    instance: Ident
    uptime_s: Annotated[float, Field(ge=0.0)] = 0.0  # s
    received: Counters = Field(default_factory=dict)  # per topic
    rejected: Counters = Field(default_factory=dict)  # per topic, failed decode()
    dropped: Counters = Field(default_factory=dict)  # per topic, overwritten before use
    published: Counters = Field(default_factory=dict)  # per topic
    latency_ms: dict[Annotated[str, Field(max_length=80)], LatencySummary] = Field(
        default_factory=dict
    )
    rss_mb: Annotated[float, Field(ge=0.0)] | None = None  # MiB
    cpu_percent: Annotated[float, Field(ge=0.0)] | None = None  # % of one core


MESSAGE_TYPES: dict[str, type[Message]] = {
    cls.__name__: cls
    for cls in (
        Frame,
        Detection,
        GestureCommand,
        Control,
        Setpoint,
        Telemetry,
        ParamUpdate,
        ParamResult,
        LinkStatus,
        StabilizerState,
        ServiceStats,
    )
}
