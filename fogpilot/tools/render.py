"""Human- and JSON-friendly views of messages (frames summarised, never dumped)."""

from __future__ import annotations

import base64
import json
from typing import Any

import msgpack

from fogpilot.schemas import DecodeError, Frame, Message, decode
from fogpilot.schemas.keys import schema_for_key


def _plain(value: Any, *, full_bytes: bool) -> Any:
    if isinstance(value, bytes | bytearray):
        if full_bytes:
            return base64.b64encode(bytes(value)).decode("ascii")
        return f"<{len(value)} bytes>"
    if isinstance(value, dict):
        return {str(k): _plain(v, full_bytes=full_bytes) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v, full_bytes=full_bytes) for v in value]
    return value


def message_fields(message: Message, *, full_bytes: bool = False) -> dict[str, Any]:
    fields: dict[str, Any] = _plain(message.model_dump(), full_bytes=full_bytes)
    return fields


def decode_for_key(key: str, payload: bytes, prefix: str = "fogpilot") -> Message | None:
    """Decode a payload by the schema its key carries (None: not a fogpilot data key)."""
    schema = schema_for_key(key, prefix)
    return None if schema is None else decode(payload, schema)


def to_json(key: str, payload: bytes, *, full_bytes: bool = False, prefix: str = "fogpilot") -> str:
    """JSON of a sample: the validated message, or generic msgpack when the key is unknown."""
    try:
        message = decode_for_key(key, payload, prefix)
    except DecodeError as exc:
        return json.dumps({"invalid": exc.reason, "schema": exc.schema, "size": len(payload)})
    if message is not None:
        return json.dumps(message_fields(message, full_bytes=full_bytes))
    try:
        generic = msgpack.unpackb(payload, raw=False)
    except Exception:
        return json.dumps({"raw": f"<{len(payload)} bytes>"})
    return json.dumps(_plain(generic, full_bytes=full_bytes), default=str)


def one_line(message: Message) -> str:
    """A compact ``name=value`` line; frames show size and encoding only."""
    if isinstance(message, Frame):
        return (
            f"Frame cam={message.cam} seq={message.seq} {message.width}x{message.height} "
            f"{message.encoding} {len(message.data) / 1024:.1f}kB"
        )
    parts = []
    for name, value in message.model_dump().items():
        if value is None or name == "stamp_ns":
            continue
        if isinstance(value, float):
            parts.append(f"{name}={value:.3g}")
        elif isinstance(value, dict):
            parts.append(f"{name}={json.dumps(_plain(value, full_bytes=False))}")
        else:
            parts.append(f"{name}={value}")
    return f"{type(message).__name__} " + " ".join(parts)
