"""msgpack codec: one map per message, the model's fields plus ``"v"``.

``decode()`` is the trust boundary of every process. Whatever the bytes are, it either
returns a valid, frozen model or raises :class:`DecodeError`; no other exception escapes.
"""

from __future__ import annotations

from typing import Any, TypeVar

import msgpack
from pydantic import ValidationError

from fogpilot.schemas.messages import MAX_FRAME_BYTES, MESSAGE_TYPES, Frame, Message

SCHEMA_VERSION = 1
MSGPACK_MIME = "application/msgpack"
# Frames carry an image; everything else is a few hundred bytes. Anything larger is refused
# before it is parsed so a hostile peer cannot make us allocate.
MAX_FRAME_PAYLOAD = MAX_FRAME_BYTES + 4096
MAX_MESSAGE_PAYLOAD = 64 * 1024

M = TypeVar("M", bound=Message)


class DecodeError(ValueError):
    """A payload that is not a valid message of the expected type."""

    def __init__(self, schema: str, reason: str) -> None:
        super().__init__(f"{schema}: {reason}")
        self.schema = schema
        self.reason = reason


def encode(message: Message) -> bytes:
    """Serialize ``message`` to its msgpack map with the schema version."""
    fields = message.model_dump(mode="python")
    fields["v"] = SCHEMA_VERSION
    packed: bytes = msgpack.packb(fields, use_bin_type=True)
    return packed


def encoding_for(schema: type[Message]) -> str:
    """Zenoh encoding string, ``application/msgpack;fogpilot.<Type>``."""
    return f"{MSGPACK_MIME};fogpilot.{schema.__name__}"


def _max_payload(schema: type[Message]) -> int:
    return MAX_FRAME_PAYLOAD if issubclass(schema, Frame) else MAX_MESSAGE_PAYLOAD


def _unpack(payload: bytes, schema: str, limit: int) -> dict[str, Any]:
    if not isinstance(payload, bytes | bytearray | memoryview):
        raise DecodeError(schema, f"payload is {type(payload).__name__}, not bytes")
    if len(payload) > limit:
        raise DecodeError(schema, f"payload of {len(payload)} bytes exceeds {limit}")
    try:
        fields = msgpack.unpackb(
            payload,
            raw=False,
            strict_map_key=True,
            use_list=True,
        )
    except Exception as exc:  # msgpack raises many unrelated types on garbage
        raise DecodeError(schema, f"not msgpack: {type(exc).__name__}") from None
    if not isinstance(fields, dict):
        raise DecodeError(schema, f"top level is {type(fields).__name__}, not a map")
    return fields


def decode(payload: bytes, schema: type[M]) -> M:
    """Parse and validate ``payload`` as ``schema``; raise only :class:`DecodeError`."""
    name = schema.__name__
    fields = _unpack(payload, name, _max_payload(schema))
    version = fields.pop("v", None)
    if type(version) is not int:
        raise DecodeError(name, "missing or non-integer schema version 'v'")
    if version != SCHEMA_VERSION:
        raise DecodeError(name, f"unknown schema version {version}")
    try:
        return schema.model_validate(fields)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ())) or "message"
        raise DecodeError(name, f"{where}: {first.get('msg', 'invalid')}") from None
    except Exception as exc:  # validators must never leak another exception type
        raise DecodeError(name, f"invalid: {type(exc).__name__}") from None


def decode_any(payload: bytes, schema_name: str) -> Message:
    """Decode by schema name (``"Setpoint"`` or ``"fogpilot.Setpoint"``)."""
    name = schema_name.removeprefix("fogpilot.")
    schema = MESSAGE_TYPES.get(name)
    if schema is None:
        raise DecodeError(schema_name, "unknown schema")
    return decode(payload, schema)
