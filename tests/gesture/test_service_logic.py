"""Service logic without Zenoh: messages out, bad frames rejected and counted."""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest
from pydantic import ValidationError

from fogpilot.schemas.codec import DecodeError, decode, encode
from fogpilot.schemas.messages import Frame
from fogpilot.services.gesture.pipeline import GesturePipeline
from fogpilot.services.gesture.service import BadFrame, GestureLogic, frame_image
from fogpilot.synth.stream import synthetic_stream


def _jpeg(img: np.ndarray, seq: int, width: int = 640, height: int = 480) -> Frame:
    data = cv2.imencode(".jpg", img)[1].tobytes()
    return Frame(
        seq=seq,
        stamp_ns=seq * 33_333_333,
        cam="cam0",
        width=width,
        height=height,
        encoding="jpeg",
        data=data,
    )


@pytest.fixture(scope="module")
def images() -> list[np.ndarray]:
    return [f for f, _ in itertools.islice(synthetic_stream(1003), 40)]


def test_good_frames_give_detections_and_a_first_command(images: list[np.ndarray]) -> None:
    logic = GestureLogic("cam0", "cf1", preview=True)
    outs = [
        logic.handle(_jpeg(img, i + 1), (i + 1) * 33_333_333 + 5_000_000)
        for i, img in enumerate(images)
    ]
    assert all(o is not None for o in outs)
    first = outs[0]
    assert first is not None and first.command is not None
    assert first.command.uav == "cf1" and first.command.gesture == "none"
    assert first.detection.frame_seq == 1 and first.detection.latency_ms == pytest.approx(5.0)
    assert first.preview is not None and first.preview.encoding == "jpeg"
    assert sum(o.preview is not None for o in outs if o) <= 40 * 10 / 30 + 1  # <= 10 Hz
    for o in outs:
        assert o is not None
        decode(encode(o.detection), type(o.detection))  # every field within its schema


def test_bad_frames_are_rejected_counted_and_the_logic_keeps_going(
    images: list[np.ndarray],
) -> None:
    logic = GestureLogic("cam0", "cf1")
    assert logic.handle(_jpeg(images[0], 1), 1) is not None
    corrupt = Frame(
        seq=2,
        stamp_ns=2,
        cam="cam0",
        width=640,
        height=480,
        encoding="jpeg",
        data=b"\xff\xd8" + b"\x00garbage" * 20,
    )
    liar = _jpeg(images[1], 3).model_copy(update={"width": 320, "height": 240})
    small = _jpeg(cv2.resize(images[2], (320, 240)), 4, 320, 240)
    truncated = _jpeg(images[3], 5)
    truncated = truncated.model_copy(update={"data": truncated.data[:200]})
    for bad in (corrupt, liar, small, truncated):
        assert logic.handle(bad, 10) is None
    assert logic.rejected["corrupt_jpeg"] >= 1
    assert logic.rejected["size_mismatch"] == 1 and logic.rejected["wrong_size"] == 1
    assert sum(logic.rejected.values()) == 4
    assert logic.handle(_jpeg(images[4], 6), 11) is not None


def test_zero_bytes_and_lying_raw_frames_never_reach_the_logic() -> None:
    with pytest.raises(ValidationError):
        Frame(seq=1, stamp_ns=1, cam="cam0", width=640, height=480, encoding="bgr8", data=b"")
    with pytest.raises(ValidationError):
        Frame(
            seq=1,
            stamp_ns=1,
            cam="cam0",
            width=640,
            height=480,
            encoding="bgr8",
            data=b"\x00" * 100,
        )
    with pytest.raises(DecodeError):
        decode(b"", Frame)


def test_heartbeats_follow_frames_and_stop_with_them(images: list[np.ndarray]) -> None:
    """Heartbeats at >= 3 Hz while frames flow; garbage frames, like no frames, publish
    nothing, so a dead camera shows up downstream as a stale gesture stream."""
    logic = GestureLogic("cam0", "cf1")
    period = 33_333_333
    outs = [logic.handle(_jpeg(img, i + 1), (i + 1) * period) for i, img in enumerate(images)]
    stamps = [o.command.origin_stamp_ns for o in outs if o is not None and o.command]
    assert len(stamps) >= 2 and max(np.diff(stamps)) <= 1e9 / 3
    garbage = _jpeg(images[0], 100).model_copy(update={"data": b"\xff\xd8garbage"})
    late = (len(images) + 30) * period  # 1 s after the last good frame
    assert logic.handle(garbage, late) is None
    assert logic.rejected["corrupt_jpeg"] == 1


def test_jpeg_is_decoded_reduced_and_detections_stay_in_frame_coordinates(
    images: list[np.ndarray],
) -> None:
    """640 px frames are decoded at half size (the detector works at 320 px anyway); the
    detections match those of a full-size decode (the offline path), in full-res px."""
    logic, offline = GestureLogic("cam0", "cf1"), GesturePipeline("robust")
    assert logic.pipeline.reduction(640) == 2 and logic.pipeline.reduction(320) == 1
    both = 0
    for i, img in enumerate(images):
        frame = _jpeg(img, i + 1)
        out = logic.handle(frame, (i + 1) * 33_333_333)
        full, one = frame_image(frame)
        assert one == 1.0 and full.shape == (480, 640, 3)
        ref = offline.step(full, frame.stamp_ns / 1e9).result
        assert out is not None
        det = out.detection
        if det.found and ref.found:
            both += 1
            assert abs(det.x - ref.x) < 4 and abs(det.y - ref.y) < 4  # px, full resolution
            assert det.area == pytest.approx(ref.area, rel=0.15)
    assert both > len(images) // 2


def test_reduced_decode_checks_the_header_of_odd_sizes() -> None:
    img = np.full((481, 641, 3), 128, np.uint8)
    frame = _jpeg(img, 1, 641, 481)
    out, scale = frame_image(frame, reduce=2)
    assert out.shape == (241, 321, 3) and scale == pytest.approx(641 / 321)
    with pytest.raises(BadFrame):
        frame_image(frame.model_copy(update={"width": 643}), reduce=2)
    with pytest.raises(BadFrame):
        frame_image(frame.model_copy(update={"height": 479}), reduce=2)
