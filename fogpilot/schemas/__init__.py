"""Wire messages of fogpilot: pydantic models, the msgpack codec and the key space.

This package is a leaf: it imports no service and no transport.
"""

from fogpilot.schemas.codec import (
    SCHEMA_VERSION,
    DecodeError,
    decode,
    decode_any,
    encode,
    encoding_for,
)
from fogpilot.schemas.keys import Keys, parse_key, schema_for_key
from fogpilot.schemas.messages import (
    ACTIONS,
    GESTURES,
    MESSAGE_TYPES,
    Control,
    Detection,
    Frame,
    GestureCommand,
    LatencySummary,
    LinkStatus,
    Message,
    ParamResult,
    ParamUpdate,
    ServiceStats,
    Setpoint,
    StabilizerState,
    Telemetry,
)

__all__ = [
    "ACTIONS",
    "GESTURES",
    "MESSAGE_TYPES",
    "SCHEMA_VERSION",
    "Control",
    "DecodeError",
    "Detection",
    "Frame",
    "GestureCommand",
    "Keys",
    "LatencySummary",
    "LinkStatus",
    "Message",
    "ParamResult",
    "ParamUpdate",
    "ServiceStats",
    "Setpoint",
    "StabilizerState",
    "Telemetry",
    "decode",
    "decode_any",
    "encode",
    "encoding_for",
    "parse_key",
    "schema_for_key",
]
