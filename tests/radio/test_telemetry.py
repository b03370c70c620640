"""Log block planning (<= 26 bytes each) and merging of block samples into Telemetry."""

from __future__ import annotations

import pytest

from fogpilot.services.radio.telemetry import (
    FIELD_OF,
    MAX_BLOCK_BYTES,
    TelemetryMerger,
    TelemetryPlanError,
    plan_blocks,
    plan_telemetry,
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


# What the stabilizer's estimator and correction read from every Telemetry.
FILTERED = (
    "stabilizer.roll",
    "stabilizer.pitch",
    "stabilizer.yaw",
    "stabilizer.thrust",
    "stateEstimate.z",
    "stateEstimate.vz",
    "stateEstimate.vx",
    "stateEstimate.vy",
    "gyro.x",
    "gyro.y",
    "gyro.z",
    "pid_rate.roll_outI",
    "pid_rate.pitch_outI",
    "pid_attitude.roll_outI",
    "pid_attitude.pitch_outI",
)


def test_dense_layout_two_packets_per_period_and_fp16_only_where_it_fits() -> None:
    plan = plan_telemetry(FULL_TOC)
    assert plan.packets_per_period == 2 and len(plan.slow) == 1
    assert max(sum(v.size for v in b) for b in plan.fast + plan.slow) <= MAX_BLOCK_BYTES
    fast = {v.name: v for b in plan.fast for v in b}
    slow = {v.name: v for b in plan.slow for v in b}
    assert sorted([*fast, *slow]) == sorted(FIELD_OF)  # nothing dropped
    assert set(FILTERED) <= set(fast)  # everything the stabilizer filters at 100 Hz
    for name in ("stabilizer.roll", "stabilizer.yaw", "stabilizer.thrust", "stateEstimate.z"):
        assert fast[name].fetch_as == "float", name  # yaw at 180 deg: fp16 steps 0.125 deg
    assert {fast[f"motor.m{i}"].fetch_as for i in range(1, 5)} == {"uint16_t"}
    # FP16 only for floats; an integer variable is fetched as stored.
    ints = FULL_TOC | {"gyro.x": "int16_t"}
    gyro = next(v for b in plan_telemetry(ints).fast for v in b if v.name == "gyro.x")
    assert gyro.fetch_as == "int16_t"
    assert plan_telemetry(FULL_TOC, "float").fast == plan_blocks(FULL_TOC)


def test_fp16_keeps_the_filtered_values_within_their_noise() -> None:
    import struct

    for value, tolerance in ((123.4, 0.07), (-16650.0, 8.0), (59.9, 0.04), (0.731, 0.0005)):
        (back,) = struct.unpack("<e", struct.pack("<e", value))
        assert abs(back - value) <= tolerance, (value, back)


def test_slow_block_values_ride_along_until_the_next_one() -> None:
    merger = TelemetryMerger("cf1", 2, n_slow=1)
    fast0, fast1 = ATTITUDE, {"gyro.x": 1.0}
    assert merger.add(0, 10, fast0) == []
    first = merger.add(1, 10, fast1)[0]
    assert first.vbat is None  # no slow sample yet
    assert merger.add(2, 10, {"pm.vbat": 4.1}) == []  # slow: not part of a round
    merger.add(0, 20, fast0)
    second = merger.add(1, 20, fast1)[0]
    merger.add(0, 30, fast0)
    third = merger.add(1, 30, fast1)[0]
    assert second.vbat == third.vbat == pytest.approx(4.1)
    assert [m.seq for m in (first, second, third)] == [1, 2, 3]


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
