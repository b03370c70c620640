"""MCAP flight logs: JSON messages with JSON-schema schemas, one channel per key.

JSON (not msgpack) because Foxglove and the mcap tools display it as is; bytes fields
(frame data) are base64. ``log_time`` is the recorder's receipt time, ``publish_time``
the message's own ``stamp_ns``.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from mcap.reader import make_reader
from mcap.writer import Writer

from fogpilot.schemas import Message

PROFILE = "fogpilot"


def _jsonable(value: Any) -> Any:
    if isinstance(value, bytes | bytearray):
        return base64.b64encode(bytes(value)).decode("ascii")
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    return value


class FlightLogWriter:
    """Appends validated messages to an MCAP file."""

    def __init__(self, stream: IO[bytes]) -> None:
        self._writer = Writer(stream)
        self._writer.start(profile=PROFILE, library="fogpilot")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.count = 0

    def _channel(self, key: str, message: Message) -> int:
        channel = self._channels.get(key)
        if channel is not None:
            return channel
        name = f"fogpilot.{type(message).__name__}"
        schema = self._schemas.get(name)
        if schema is None:
            schema_json = json.dumps(type(message).model_json_schema()).encode()
            schema = self._writer.register_schema(name, "jsonschema", schema_json)
            self._schemas[name] = schema
        channel = self._writer.register_channel(key, "json", schema)
        self._channels[key] = channel
        return channel

    def write(self, key: str, message: Message, log_time_ns: int) -> None:
        data = json.dumps(_jsonable(message.model_dump())).encode()
        self._writer.add_message(
            self._channel(key, message),
            log_time=log_time_ns,
            data=data,
            publish_time=message.stamp_ns,
            sequence=self.count,
        )
        self.count += 1

    def write_event(self, key: str, text: str, log_time_ns: int) -> None:
        """A free-form operator event (``fogpilot up`` notes take-off, landing, faults)."""
        channel = self._channels.get(key)
        if channel is None:
            schema = self._writer.register_schema(
                "fogpilot.Event",
                "jsonschema",
                json.dumps({"type": "object", "properties": {"text": {"type": "string"}}}).encode(),
            )
            channel = self._channels[key] = self._writer.register_channel(key, "json", schema)
        self._writer.add_message(
            channel,
            log_time=log_time_ns,
            publish_time=log_time_ns,
            data=json.dumps({"text": text}).encode(),
        )

    def close(self) -> None:
        self._writer.finish()


@dataclass(frozen=True)
class LoggedMessage:
    key: str
    schema: str  # "fogpilot.Telemetry"
    log_time_ns: int
    fields: dict[str, Any]


def read_flight_log(path: Path, *, skip_frames: bool = True) -> Iterator[LoggedMessage]:
    """Every message of an MCAP flight log in log-time order (frames skipped by default)."""
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            name = schema.name if schema is not None else ""
            if skip_frames and name == "fogpilot.Frame":
                continue
            yield LoggedMessage(channel.topic, name, message.log_time, json.loads(message.data))
