"""Codec plugin for ``zenoh-cli`` (entry points ``zenoh_cli.codecs.{decoders,encoders}``).

  zenoh --connect tcp/127.0.0.1:7447 subscribe -k 'fogpilot/**' --decoder fogpilot
  zenoh --connect tcp/127.0.0.1:7447 put -k fogpilot/uav/cf1/control \\
        --encoder fogpilot -v '{"action": "stop"}'

The encoder validates the JSON against the key's schema. For convenience it fills
``stamp_ns`` (now), ``seq`` (0) and the ``uav``/``cam`` id of the key when they are missing.
"""

from __future__ import annotations

import json
import os
import time
from typing import Any

from fogpilot.schemas import encode
from fogpilot.schemas.keys import parse_key, schema_for_key
from fogpilot.tools.render import to_json

_PREFIX = os.environ.get("FOGPILOT_PREFIX", "fogpilot")


def decode_to_json(key: object, value: bytes) -> str:
    """zenoh-cli decoder: sample -> JSON text (frame bytes summarised).

    zenoh-cli passes the key as a ``zenoh.KeyExpr`` for samples and as ``str`` elsewhere.
    """
    key = str(key)
    full = os.environ.get("FOGPILOT_CODEC_FULL_BYTES") == "1"
    return to_json(key, value, full_bytes=full, prefix=_PREFIX)


def encode_from_json(key: object, value: str) -> bytes:
    """zenoh-cli encoder: JSON text -> validated msgpack message for ``key``."""
    key = str(key)
    schema = schema_for_key(key, _PREFIX)
    if schema is None:
        raise ValueError(f"{key} is not a fogpilot data key (fogpilot/cam|uav/<id>/<topic>)")
    fields: dict[str, Any] = json.loads(value)
    if not isinstance(fields, dict):
        raise ValueError("the message must be a JSON object")
    fields.pop("v", None)
    fields.setdefault("stamp_ns", time.time_ns())
    fields.setdefault("seq", 0)
    parsed = parse_key(key, _PREFIX)
    if parsed is not None and parsed.scope in schema.model_fields:
        fields.setdefault(parsed.scope, parsed.ident)
    # JSON has no bytes: Frame data arrives base64-encoded.
    if isinstance(fields.get("data"), str):
        import base64

        fields["data"] = base64.b64decode(fields["data"])
    return encode(schema.model_validate(fields, strict=False))
