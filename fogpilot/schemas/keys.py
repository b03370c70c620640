"""Key space of DESIGN.md: ``<prefix>/cam/<cam>/<topic>``, ``<prefix>/uav/<uav>/<topic>``,
``<prefix>/alive/<service>/<instance>`` and ``<prefix>/stats/<service>/<instance>``.

Ids sit at a fixed depth so ``*`` works in subscriptions and in access-control rules.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from fogpilot.schemas.messages import (
    Control,
    Detection,
    Frame,
    GestureCommand,
    LinkStatus,
    Message,
    ParamResult,
    ParamUpdate,
    ServiceStats,
    Setpoint,
    StabilizerState,
    Telemetry,
)

DEFAULT_PREFIX = "fogpilot"
_ID = re.compile(r"^[A-Za-z0-9_-]{1,32}$")
_WILDCARD = re.compile(r"(^|/)(\*|\*\*|\$\*)(/|$)|\$\*")

CAM_TOPICS: dict[str, type[Message]] = {
    "frame": Frame,
    "detection": Detection,
    "preview": Frame,
}
UAV_TOPICS: dict[str, type[Message]] = {
    "gesture": GestureCommand,
    "control": Control,
    "setpoint": Setpoint,
    "telemetry": Telemetry,
    "param": ParamUpdate,
    "param_result": ParamResult,
    "link": LinkStatus,
    "state": StabilizerState,
}


def has_wildcard(key: str) -> bool:
    """True when ``key`` is a key *expression* rather than one concrete key."""
    return bool(_WILDCARD.search(key)) or "*" in key


def _check_id(kind: str, value: str) -> str:
    if value != "*" and not _ID.match(value):
        raise ValueError(f"invalid {kind} id {value!r}: use 1-32 of A-Z a-z 0-9 _ -")
    return value


@dataclass(frozen=True)
class Keys:
    """Key builders under one root prefix. Pass ``"*"`` as an id to build a wildcard."""

    prefix: str = DEFAULT_PREFIX

    def cam(self, cam: str, topic: str) -> str:
        if topic not in CAM_TOPICS:
            raise ValueError(f"unknown camera topic {topic!r}")
        return f"{self.prefix}/cam/{_check_id('cam', cam)}/{topic}"

    def uav(self, uav: str, topic: str) -> str:
        if topic not in UAV_TOPICS:
            raise ValueError(f"unknown drone topic {topic!r}")
        return f"{self.prefix}/uav/{_check_id('uav', uav)}/{topic}"

    def frame(self, cam: str) -> str:
        return self.cam(cam, "frame")

    def detection(self, cam: str) -> str:
        return self.cam(cam, "detection")

    def preview(self, cam: str) -> str:
        return self.cam(cam, "preview")

    def gesture(self, uav: str) -> str:
        return self.uav(uav, "gesture")

    def control(self, uav: str) -> str:
        return self.uav(uav, "control")

    def setpoint(self, uav: str) -> str:
        return self.uav(uav, "setpoint")

    def telemetry(self, uav: str) -> str:
        return self.uav(uav, "telemetry")

    def param(self, uav: str) -> str:
        return self.uav(uav, "param")

    def param_result(self, uav: str) -> str:
        return self.uav(uav, "param_result")

    def link(self, uav: str) -> str:
        return self.uav(uav, "link")

    def state(self, uav: str) -> str:
        return self.uav(uav, "state")

    def alive(self, service: str, instance: str) -> str:
        return (
            f"{self.prefix}/alive/{_check_id('service', service)}/{_check_id('instance', instance)}"
        )

    def stats(self, service: str, instance: str) -> str:
        return (
            f"{self.prefix}/stats/{_check_id('service', service)}/{_check_id('instance', instance)}"
        )


@dataclass(frozen=True)
class ParsedKey:
    """A concrete key split into its parts; ``scope`` is cam, uav, alive or stats."""

    scope: str
    ident: str
    topic: str


def parse_key(key: str, prefix: str = DEFAULT_PREFIX) -> ParsedKey | None:
    """Split a concrete key of our key space, or None when it is not one of ours."""
    parts = key.split("/")
    root = prefix.split("/")
    if parts[: len(root)] != root or len(parts) != len(root) + 3:
        return None
    scope, ident, topic = parts[len(root) :]
    if not _ID.match(ident):
        return None
    if scope == "cam" and topic in CAM_TOPICS:
        return ParsedKey(scope, ident, topic)
    if scope == "uav" and topic in UAV_TOPICS:
        return ParsedKey(scope, ident, topic)
    if scope in ("alive", "stats") and _ID.match(topic):
        return ParsedKey(scope, ident, topic)
    return None


def schema_for_key(key: str, prefix: str = DEFAULT_PREFIX) -> type[Message] | None:
    """The message type carried on a concrete key, if any (liveliness keys carry none)."""
    parsed = parse_key(key, prefix)
    if parsed is None:
        return None
    if parsed.scope == "cam":
        return CAM_TOPICS[parsed.topic]
    if parsed.scope == "uav":
        return UAV_TOPICS[parsed.topic]
    if parsed.scope == "stats":
        return ServiceStats
    return None
