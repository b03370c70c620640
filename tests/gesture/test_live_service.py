"""The live gesture service end to end: router and gesture service as real processes.

For the clip test the test itself plays the camera (a labelled clip, JPEG at the
camera's default quality, paced at 30 fps), so it knows which clip frame every
``frame_seq`` is. Frames the intake sheds under load (newest-wins, drop QoS) change
what the debouncer sees; the test therefore replays exactly the frames the service
processed, in its order and with their stamps, through the offline pipeline and
requires the same detections and commands, and separately that the offline pipeline
turns the whole clip into its labelled strokes. Everything the test sees comes over
Zenoh and is decoded with ``fogpilot.schemas``.
"""

from __future__ import annotations

import csv
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest
import zenoh

from fogpilot.schemas.messages import Detection, Frame, GestureCommand, ServiceStats
from fogpilot.services.gesture.detect import iter_video
from fogpilot.services.gesture.pipeline import GesturePipeline
from fogpilot.services.gesture.scoring import strokes
from fogpilot.services.gesture.service import frame_image
from fogpilot.synth.clips import write_clip
from fogpilot.synth.scene import SceneSpec
from fogtest.clients import matched_publisher, wait_for_stats
from fogtest.gesture_clients import Collector, frame_payload, jpeg
from fogtest.harness import Harness

FRAME_KEY = "fogpilot/cam/cam0/frame"
CLIP_SEED = 2100  # held out: the detector was tuned on seeds 0-99
FPS = 30.0
JPEG_QUALITY = 85  # the camera service's default
STALE_S = 0.5  # after the last frame, no command may arrive later than this


@dataclass(frozen=True)
class Clip:
    jpegs: list[bytes]  # index = frame_seq
    labels: list[str]


def _clip(tmp_path: Path) -> Clip:
    video = tmp_path / "live.mp4"
    write_clip(SceneSpec("clean", CLIP_SEED), 150, video)
    with video.with_suffix(".csv").open(newline="") as fh:
        labels = [row["label"] for row in csv.DictReader(fh)]
    params = [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY]
    jpegs = [bytes(cv2.imencode(".jpg", f, params)[1].tobytes()) for _, f, _ in iter_video(video)]
    return Clip(jpegs, labels)


def _play(pub: zenoh.Publisher, clip: Clip) -> list[int]:
    """Publish the clip at ``FPS`` on absolute deadlines; returns each frame's stamp (ns)."""
    pace, start = threading.Event(), time.monotonic()
    stamps: list[int] = []
    for seq, data in enumerate(clip.jpegs):
        pace.wait(max(0.0, start + seq / FPS - time.monotonic()))  # pacing, not sync
        stamps.append(time.time_ns())
        pub.put(frame_payload(seq, 640, 480, "jpeg", data, stamp_ns=stamps[-1]))
    return stamps


def _finish(
    pub: zenoh.Publisher, clip: Clip, stamps: list[int], dets: Collector[Detection]
) -> None:
    """Resend the last frame (same payload) until it is processed (frames are drop-QoS)."""
    last = len(clip.jpegs) - 1
    payload = frame_payload(last, 640, 480, "jpeg", clip.jpegs[last], stamp_ns=stamps[last])
    for _ in range(5):
        if dets.wait_until(lambda d: any(x.frame_seq == last for x in d), 2.0):
            return
        pub.put(payload)
    raise AssertionError(f"frame {last} never processed; last detection: {dets.messages()[-1:]}")


Published = tuple[str, bool, int]  # gesture, heartbeat, origin stamp (ns)


def _replay(
    clip: Clip, stamps: list[int], processed: list[int]
) -> tuple[list[str], list[Published]]:
    """The offline pipeline over the frames ``processed`` (seqs, in order): raw labels
    per frame and what it publishes."""
    pipe = GesturePipeline("robust")
    raws: list[str] = []
    pubs: list[Published] = []
    for seq in processed:
        frame = Frame(
            seq=seq,
            stamp_ns=stamps[seq],
            cam="cam0",
            width=640,
            height=480,
            encoding="jpeg",
            data=clip.jpegs[seq],
        )
        img, scale = frame_image(frame, reduce=pipe.reduction(frame.width))  # the service's
        step = pipe.step(img, stamps[seq] / 1e9, scale)  # decoder and scale
        raws.append(step.result.raw)
        if step.publish is not None:
            pubs.append((step.publish.gesture, step.publish.heartbeat, stamps[seq]))
    return raws, pubs


def _changes(pubs: list[Published]) -> list[str]:
    return [g for g, heartbeat, _ in pubs if not heartbeat and g != "none"]


def _in_order(got: list[str], want: list[str]) -> bool:
    """``got`` is ``want`` with some items left out (a subsequence)."""
    rest = iter(want)
    return all(g in rest for g in got)


@pytest.mark.slow
def test_strokes_of_a_clip_arrive_as_commands_in_order(harness: Harness, tmp_path: Path) -> None:
    clip = _clip(tmp_path)
    want = [s.label for s in strokes(clip.labels)]
    all_stamps = [int(i * 1e9 / FPS) for i in range(len(clip.jpegs))]
    assert _changes(_replay(clip, all_stamps, list(range(len(clip.jpegs))))[1]) == want
    harness.start(
        "gesture", "gesture", "--cam", "cam0", "--uav", "cf1", "--preview", service="gesture"
    )
    cmds, dets, prev = Collector(GestureCommand), Collector(Detection), Collector(Frame)
    harness.session.declare_subscriber("fogpilot/uav/cf1/gesture", cmds)
    harness.session.declare_subscriber("fogpilot/cam/cam0/detection", dets)
    harness.session.declare_subscriber("fogpilot/cam/cam0/preview", prev)
    pub = matched_publisher(harness.session, FRAME_KEY)
    stamps = _play(pub, clip)
    _finish(pub, clip, stamps, dets)
    detections = sorted(dets.messages(), key=lambda d: d.seq)
    # one Detection per processed frame: none lost between the service and the test
    assert [d.seq for d in detections] == list(range(1, len(detections) + 1))
    processed = [d.frame_seq for d in detections]
    # newest-wins intake: frames are processed in capture order, never twice, never a
    # backlog replayed. How many are shed depends on the machine's load, which a test
    # must not judge (the e2e benchmark reports shed rates).
    assert all(a < b for a, b in zip(processed, processed[1:], strict=False))
    # (how long each took is the machine's load: the e2e benchmark reports latencies)
    assert all(d.frame_stamp_ns == stamps[d.frame_seq] for d in detections)
    raws, expected = _replay(clip, stamps, processed)
    assert [d.raw for d in detections] == raws
    # commands: exactly what the pipeline publishes for the frames the service processed
    last_det = max(t for t, _ in dets.items)
    assert cmds.wait_until(lambda c: len(c) >= len(expected), 2.0)
    commands = sorted(cmds.messages(), key=lambda c: c.seq)
    assert [(c.gesture, c.heartbeat, c.origin_stamp_ns) for c in commands] == expected
    if processed == list(range(len(clip.jpegs))):
        assert _changes(expected) == want  # nothing shed: every stroke, in order
    else:  # shed frames may cost a stroke, never add one or change the order
        assert _in_order(_changes(expected), want), (_changes(expected), want)
    # >= 3 Hz while frames flow: between two commands at most 1/3 s of frame time, plus
    # whatever the longest run of frames the service shed in between added (a busy
    # machine sheds frames; a heartbeat can only ride on a frame that is processed).
    origin = np.array([c.origin_stamp_ns for c in commands]) / 1e9
    done = np.array(sorted(stamps[i] for i in processed)) / 1e9
    for a, b in zip(origin, origin[1:], strict=False):
        inside = done[(done >= a) & (done <= b)]
        shed_s = max(0.0, float(np.diff(inside).max()) - 1 / FPS) if len(inside) > 1 else 0.0
        assert b - a <= 1 / 3 + shed_s + 1e-6, f"heartbeat below 3 Hz at {a:.3f} s"
    # no frames, no heartbeats: the drone must see the gesture stream go stale
    assert not cmds.wait_until(lambda c: len(c) > len(commands), 2 * STALE_S), (
        "a command arrived after the frames stopped"
    )
    assert max(t for t, _ in cmds.items) <= last_det + STALE_S * 1e9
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
    handled = [d for d in dets.messages() if d.frame_seq in burst]
    assert len(handled) < len(burst)  # frames were overwritten, not queued
    # no backlog: nothing of the burst is processed after the newer marker (judged by
    # order, not by wall-clock latency, which is the machine's load)
    assert all(d.seq < last.seq for d in handled)
    in_order = [d.frame_seq for d in sorted(handled, key=lambda d: d.seq)]
    assert in_order == sorted(in_order)  # newest-wins: never an older frame after a newer
    stats = wait_for_stats(
        harness.session, "gesture", "gesture", lambda s: s.dropped.get("frame", 0) > 0
    )
    assert stats.rejected.get("frame", 0) == 6
