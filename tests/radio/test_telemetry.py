"""Log block planning (<= 26 bytes each) and merging of block samples into Telemetry."""

from __future__ import annotations

import pytest

from fogpilot.services.radio.telemetry import (
    FIELD_OF,
    MAX_BLOCK_BYTES,
    TelemetryMerger,
    TelemetryPlanError,
    plan_blocks,
    sanitize,
)

FULL_TOC = {name: "float" for name in FIELD_OF} | {f"motor.m{i}": "uint16_t" for i in range(1, 5)}
ATTITUDE = {"stabilizer.roll": 1.0, "stabilizer.pitch": 2.0, "stabilizer.yaw": 3.0}
ATTITUDE = ATTITUDE | {"stabilizer.thrust": 30000.0}


def test_blocks_fit_and_cover_every_present_variable() -> None:
    toc = FULL_TOC | {"unrelated.var": "float"}
    blocks = plan_blocks(toc)
    sizes = [sum(v.size for v in block) for block in blocks]
    assert max(sizes) <= MAX_BLOCK_BYTES
    names = [v.name for block in blocks for v in block]
    assert sorted(names) == sorted(FIELD_OF)
    assert [v.name for v in blocks[0][:4]] == list(ATTITUDE)
    assert len(blocks) == 4  # 22 floats + 4 u16 = 96 bytes: the u16s fill the gaps


def test_absent_variables_are_skipped_and_attitude_is_required() -> None:
    toc = {name: "float" for name in ATTITUDE} | {"pm.vbat": "float"}
    blocks = plan_blocks(toc)
    assert [[v.name for v in b] for b in blocks] == [[*ATTITUDE, "pm.vbat"]]
    with pytest.raises(TelemetryPlanError):
        plan_blocks({"pm.vbat": "float"})


def test_round_merges_blocks_into_one_message() -> None:
    merger = TelemetryMerger("cf1", 2)
    assert merger.add(0, 1000, ATTITUDE, stamp_ns=5) == []
    (message,) = merger.add(1, 1003, {"stateEstimate.z": 0.5, "pm.vbat": 3.9}, stamp_ns=6)
    assert (message.roll, message.thrust, message.z, message.vbat) == (1.0, 30000.0, 0.5, 3.9)
    assert message.drone_ms == 1000 and message.stamp_ns == 6 and message.seq == 1
    assert message.gyro_x is None  # not in the blocks: absent, not zero


def test_lost_packet_closes_the_round_early() -> None:
    merger = TelemetryMerger("cf1", 2)
    merger.add(0, 1000, ATTITUDE, stamp_ns=1)
    (partial,) = merger.add(0, 1010, ATTITUDE | {"stabilizer.roll": 5.0}, stamp_ns=2)
    assert partial.roll == 1.0 and partial.z is None
    (full,) = merger.add(1, 1012, {"stateEstimate.z": 0.4}, stamp_ns=3)
    assert full.roll == 5.0 and full.z == 0.4 and full.seq == 2


def test_round_without_attitude_is_dropped() -> None:
    merger = TelemetryMerger("cf1", 2)
    merger.add(1, 1000, {"pm.vbat": 3.9})
    assert merger.add(1, 1010, {"pm.vbat": 3.9}) == []
    assert merger.invalid == 1


def test_sanitize_wraps_clips_and_drops_non_finite() -> None:
    fields = sanitize(
        ATTITUDE
        | {"stabilizer.yaw": 190.0, "pm.vbat": 12.0, "gyro.x": float("nan"), "motor.m1": 70000}
    )
    assert fields is not None
    assert fields["yaw"] == pytest.approx(-170.0)
    assert fields["vbat"] == 10.0 and fields["m1"] == 65535.0
    assert "gyro_x" not in fields
    assert sanitize(ATTITUDE | {"stabilizer.roll": float("inf")}) is None
