"""The live gesture service end to end: router, gesture and camera as real processes.

The gesture service starts first; the camera then plays a generated, labelled clip.
Everything the test sees comes over Zenoh and is decoded with ``fogpilot.schemas``.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np
import pytest
import zenoh

from fogpilot.schemas.messages import Detection, Frame, GestureCommand, ServiceStats
from fogpilot.services.gesture.scoring import strokes
from fogpilot.synth.clips import write_clip
from fogpilot.synth.scene import SceneSpec
from fogtest.clients import matched_publisher, wait_for_stats
from fogtest.gesture_clients import Collector, frame_payload, jpeg
from fogtest.harness import Harness

FRAME_KEY = "fogpilot/cam/cam0/frame"
CLIP_SEED = 2100  # held out: the detector was tuned on seeds 0-99


def _clip(tmp_path: Path) -> tuple[Path, list[str]]:
    video = tmp_path / "live.mp4"
    write_clip(SceneSpec("clean", CLIP_SEED), 150, video)
    with video.with_suffix(".csv").open(newline="") as fh:
        labels = [row["label"] for row in csv.DictReader(fh)]
    return video, labels


def _changes(commands: list[GestureCommand]) -> list[str]:
    return [c.gesture for c in commands if not c.heartbeat and c.gesture != "none"]


@pytest.mark.slow
def test_strokes_of_a_clip_arrive_as_commands_in_order(harness: Harness, tmp_path: Path) -> None:
    video, labels = _clip(tmp_path)
    harness.start(
        "gesture", "gesture", "--cam", "cam0", "--uav", "cf1", "--preview", service="gesture"
    )
    cmds, dets, prev = Collector(GestureCommand), Collector(Detection), Collector(Frame)
    harness.session.declare_subscriber("fogpilot/uav/cf1/gesture", cmds)
    harness.session.declare_subscriber("fogpilot/cam/cam0/detection", dets)
    harness.session.declare_subscriber("fogpilot/cam/cam0/preview", prev)
    camera = harness.start("camera", "camera", "--source", f"file:{video}", "--cam", "cam0")
    assert camera.wait(30) == 0, camera.log_text()  # the file ends, the camera exits
    n = len(labels)
    assert dets.wait_until(lambda d: any(x.frame_seq >= n - 1 for x in d), 10), (
        f"last detection: {dets.messages()[-1:]}"
    )
    detections = dets.messages()
    assert len({d.frame_seq for d in detections}) >= 0.9 * n  # one per frame, few dropped
    assert all(d.frame_stamp_ns > 0 and d.latency_ms < 500 for d in detections)
    want = [s.label for s in strokes(labels)]
    commands = cmds.messages()
    assert _changes(commands) == want
    frame_stamps = {d.frame_stamp_ns for d in detections}
    assert all(c.origin_stamp_ns in frame_stamps for c in commands)
    stamps = np.array([c.origin_stamp_ns for c in commands]) / 1e9
    assert np.diff(stamps).max() <= 1 / 3, "heartbeat below 3 Hz while frames flow"
    previews = [p.stamp_ns for p in prev.messages()]
    assert len(previews) >= 3
    span = (previews[-1] - previews[0]) / 1e9
    assert (len(previews) - 1) / span <= 10.5


def _reject_one_at_a_time(harness: Harness, pub: zenoh.Publisher) -> None:
    bad = [
        frame_payload(2, 320, 240, "jpeg", b"\xff\xd8" + os.urandom(500)),  # corrupt JPEG
        frame_payload(3, 640, 480, "jpeg", jpeg(320, 240)),  # header lies about the size
        frame_payload(4, 320, 240, "jpeg", b""),  # zero bytes
        frame_payload(5, 160, 120, "jpeg", jpeg(160, 120)),  # not the stream's size
        frame_payload(6, 320, 240, "bgr8", bytes(100)),  # raw data of the wrong length
        os.urandom(300),  # not even msgpack
    ]
    for i, payload in enumerate(bad, start=1):
        pub.put(payload)

        def counted(s: ServiceStats, i: int = i) -> bool:
            return s.rejected.get("frame", 0) >= i

        # one at a time: newest-wins intake may otherwise overwrite one before it is seen
        wait_for_stats(harness.session, "gesture", "gesture", counted)


def _marker(pub: zenoh.Publisher, dets: Collector[Detection], seq: int) -> Detection:
    """Publish frame ``seq`` until its Detection comes back (frames are drop-QoS)."""
    for _ in range(5):
        pub.put(frame_payload(seq, 320, 240, "jpeg", jpeg(320, 240, seed=seq)))
        if dets.wait_until(lambda d: any(x.frame_seq == seq for x in d), 2.0):
            return next(d for d in dets.messages() if d.frame_seq == seq)
    raise AssertionError(f"no detection of frame {seq}")


@pytest.mark.slow
def test_bad_frames_are_rejected_and_a_burst_leaves_no_backlog(harness: Harness) -> None:
    harness.start("gesture", "gesture", "--cam", "cam0", "--uav", "cf1", service="gesture")
    dets = Collector(Detection)
    harness.session.declare_subscriber("fogpilot/cam/cam0/detection", dets)
    pub = matched_publisher(harness.session, FRAME_KEY)
    _marker(pub, dets, 1)  # locks the stream size to 320x240
    _reject_one_at_a_time(harness, pub)
    assert _marker(pub, dets, 7).found is not None  # still running after the garbage
    images = [jpeg(320, 240, seed=i) for i in range(8)]
    burst = range(100, 400)
    for seq in burst:
        pub.put(frame_payload(seq, 320, 240, "jpeg", images[seq % len(images)]))
    last = _marker(pub, dets, 1000)
    assert last.latency_ms < 1000, f"backlog: the marker waited {last.latency_ms:.0f} ms"
    handled = [d for d in dets.messages() if d.frame_seq in burst]
    assert len(handled) < len(burst)  # frames were overwritten, not queued
    assert all(d.latency_ms < 1000 for d in handled)
    stats = wait_for_stats(
        harness.session, "gesture", "gesture", lambda s: s.dropped.get("frame", 0) > 0
    )
    assert stats.rejected.get("frame", 0) == 6
