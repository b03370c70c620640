from __future__ import annotations

import pytest

from fogpilot.schemas import Frame, Keys, Setpoint, parse_key, schema_for_key
from fogpilot.schemas.keys import has_wildcard


def test_key_builders_follow_design() -> None:
    keys = Keys()
    assert keys.frame("cam0") == "fogpilot/cam/cam0/frame"
    assert keys.setpoint("cf1") == "fogpilot/uav/cf1/setpoint"
    assert keys.alive("radio", "cf1-host") == "fogpilot/alive/radio/cf1-host"
    assert keys.stats("gesture", "g1") == "fogpilot/stats/gesture/g1"
    assert keys.setpoint("*") == "fogpilot/uav/*/setpoint"
    assert Keys("lab/fogpilot").telemetry("cf2") == "lab/fogpilot/uav/cf2/telemetry"


@pytest.mark.parametrize("bad", ["", "a/b", "**", "a*", "x" * 33, "$*"])
def test_bad_ids_are_refused(bad: str) -> None:
    with pytest.raises(ValueError):
        Keys().setpoint(bad)


def test_parse_and_schema_lookup() -> None:
    assert schema_for_key("fogpilot/cam/cam0/frame") is Frame
    assert schema_for_key("fogpilot/cam/cam0/preview") is Frame
    assert schema_for_key("fogpilot/uav/cf1/setpoint") is Setpoint
    assert schema_for_key("fogpilot/uav/cf1/nope") is None
    assert schema_for_key("other/uav/cf1/setpoint") is None
    assert schema_for_key("fogpilot/alive/radio/x") is None
    parsed = parse_key("lab/fp/uav/cf1/telemetry", "lab/fp")
    assert parsed is not None and parsed.ident == "cf1" and parsed.topic == "telemetry"


def test_wildcards_are_detected() -> None:
    assert has_wildcard("fogpilot/uav/*/setpoint")
    assert has_wildcard("fogpilot/**")
    assert has_wildcard("fogpilot/uav/cf$*/setpoint")
    assert not has_wildcard("fogpilot/uav/cf1/setpoint")
