"""Router + camera as real processes, observed by plain zenoh clients."""

from __future__ import annotations

import signal
import threading
from pathlib import Path

import cv2
import msgpack
import numpy as np
import pytest
import zenoh

from fogpilot.core.processes import ProcessGroup, free_port
from fogtest.clients import client_config
from fogtest.harness import Harness


class FrameCollector:
    """Raw zenoh + msgpack subscriber: knows nothing of fogpilot's code."""

    def __init__(self) -> None:
        self.frames: list[dict[str, object]] = []
        self.lock = threading.Lock()
        self.enough = threading.Event()
        self.target = 0

    def __call__(self, sample: zenoh.Sample) -> None:
        fields = msgpack.unpackb(sample.payload.to_bytes(), raw=False)
        with self.lock:
            self.frames.append(fields)
            if self.target and len(self.frames) >= self.target:
                self.enough.set()


@pytest.mark.slow
def test_plain_client_sees_valid_jpeg_frames_paced_at_30_fps(harness: Harness) -> None:
    collector = FrameCollector()
    collector.target = 100
    harness.session.declare_subscriber("fogpilot/cam/cam0/frame", collector)
    harness.start("camera", "camera", "--source", "synthetic", "--cam", "cam0")
    assert collector.enough.wait(30), f"only {len(collector.frames)} frames"
    frames = collector.frames[10:100]  # skip the start-up transient
    for fields in frames:
        assert {"cam", "seq", "stamp_ns", "width", "height", "encoding", "data", "v"} <= set(fields)
        assert fields["cam"] == "cam0" and fields["encoding"] == "jpeg" and fields["v"] == 1
    # Paced at 30 fps on absolute deadlines, not free-running: no frame is stamped before
    # its deadline, so 90 frames span at least 88 periods (the first may itself be up to a
    # period late). A machine too busy to render every frame can only make them later and
    # sheds some; the schedule and the shedding are unit-tested on a fake clock
    # (tests/platform/test_pacing.py), so this check does not depend on the CPU's speed.
    stamps = np.array([int(f["stamp_ns"]) for f in frames]) / 1e9  # type: ignore[call-overload]
    span_s = float(stamps[-1] - stamps[0])
    assert span_s >= (len(frames) - 2) / 30 - 0.002, f"{len(frames)} frames in {span_s:.3f} s"
    seqs = [int(f["seq"]) for f in frames]  # type: ignore[call-overload]
    assert seqs == sorted(seqs)
    image = cv2.imdecode(np.frombuffer(frames[-1]["data"], np.uint8), cv2.IMREAD_COLOR)  # type: ignore[call-overload]
    assert image is not None and image.shape == (frames[-1]["height"], frames[-1]["width"], 3)


def _write_video(path: Path, frames: int, fps: float) -> None:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (160, 120))
    for i in range(frames):
        image = np.full((120, 160, 3), 90, np.uint8)
        cv2.circle(image, (20 + i * 2, 60), 12, (220, 60, 20), -1)
        writer.write(image)
    writer.release()


@pytest.mark.slow
def test_file_source_is_paced_at_file_rate_and_ends(harness: Harness, tmp_path: Path) -> None:
    video = tmp_path / "clip.mp4"
    _write_video(video, frames=30, fps=15.0)
    collector = FrameCollector()
    harness.session.declare_subscriber("fogpilot/cam/cam9/frame", collector)
    camera = harness.start(
        "camera",
        "camera",
        "--source",
        f"file:{video}",
        "--cam",
        "cam9",
        "--encoding",
        "bgr8",
        "--width",
        "160",
        "--height",
        "120",
    )
    assert camera.wait(20) == 0, camera.log_text()  # the file ends, the camera exits cleanly
    assert len(collector.frames) == 30
    stamps = [int(f["stamp_ns"]) for f in collector.frames]  # type: ignore[call-overload]
    rate = 29 / ((stamps[-1] - stamps[0]) / 1e9)
    assert 14.0 <= rate <= 16.0, f"{rate:.2f} frames/s for a 15 fps file"
    first = collector.frames[0]
    assert len(first["data"]) == 160 * 120 * 3  # type: ignore[arg-type]


@pytest.mark.slow
def test_client_started_before_router_waits_for_it(tmp_path: Path) -> None:
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    group = ProcessGroup(tmp_path)
    try:
        camera = group.start("camera", ["camera", "--connect", endpoint, "--instance", "early"])
        assert camera.wait_for_log("waiting for zenoh router", 20), camera.log_text()
        assert camera.alive()
        router = group.start("router", ["router", "--listen", endpoint, "--instance", "late"])
        assert router.wait_for_log("ready as", 30), router.log_text()
        session = zenoh.open(_retrying_client(endpoint))
        alive = threading.Event()
        session.liveliness().declare_subscriber(
            "fogpilot/alive/camera/early", lambda s: alive.set(), history=True
        )
        assert alive.wait(20), camera.log_text()
        session.close()
    finally:
        codes = group.stop_all()
    assert codes == {"camera": 0, "router": 0}


def _retrying_client(endpoint: str) -> zenoh.Config:
    config = client_config(endpoint)
    config.insert_json5("connect/timeout_ms", "10000")
    return config


@pytest.mark.slow
def test_sigterm_exits_zero(harness: Harness) -> None:
    """SIGTERM ends the camera cleanly. The wait only guards against a hang: how fast it
    exits is the machine's speed, not a property a test may judge."""
    camera = harness.start("camera", "camera", "--source", "synthetic:3")
    camera.signal(signal.SIGTERM)
    code = camera.wait(10)
    assert code == 0, camera.log_text()


@pytest.mark.slow
def test_camera_publishes_service_stats(harness: Harness) -> None:
    from fogpilot.schemas import ServiceStats, decode

    got: list[ServiceStats] = []
    two = threading.Event()

    def on_stats(sample: zenoh.Sample) -> None:
        got.append(decode(sample.payload.to_bytes(), ServiceStats))
        if len(got) >= 2:
            two.set()

    harness.session.declare_subscriber("fogpilot/stats/camera/cam-s", on_stats)
    harness.start("camera", "camera", "--source", "synthetic:2", instance="cam-s")
    assert two.wait(15)
    latest = got[-1]
    assert latest.service == "camera" and latest.instance == "cam-s"
    assert latest.published.get("frame", 0) > 0
    assert "encode_publish" in latest.latency_ms and latest.rss_mb is not None


@pytest.mark.hardware
def test_webcam_source_reads_frames() -> None:
    import os

    from fogpilot.services.camera.sources import open_source

    source = open_source(f"webcam:{os.environ.get('FOGPILOT_WEBCAM', '0')}")
    try:
        image = source.read()
        assert image is not None and image.ndim == 3
    finally:
        source.close()
