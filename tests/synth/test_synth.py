"""The clip generator: determinism, label contract, video round trip, stream API."""

from __future__ import annotations

import csv
import itertools
from pathlib import Path

import cv2
import numpy as np
import pytest

from fogpilot.schemas.messages import GESTURES
from fogpilot.synth.clips import write_clip
from fogpilot.synth.scene import CONDITIONS, Scene, SceneSpec, render
from fogpilot.synth.script import Motion, Script
from fogpilot.synth.stream import synthetic_stream


@pytest.mark.parametrize("condition", ["clean", "moving_distractors", "dim", "leave"])
def test_same_seed_same_frames(condition: str) -> None:
    a = list(render(SceneSpec(condition, 5), 40))
    b = list(render(SceneSpec(condition, 5), 40))
    assert [lab for _, lab in a] == [lab for _, lab in b]
    assert all(np.array_equal(fa, fb) for (fa, _), (fb, _) in zip(a, b, strict=True))


def test_different_seeds_differ() -> None:
    a = next(iter(Scene(SceneSpec("clean", 1))))[0]
    b = next(iter(Scene(SceneSpec("clean", 2))))[0]
    assert not np.array_equal(a, b)


@pytest.mark.parametrize("condition", CONDITIONS)
def test_every_condition_renders_640x480_bgr(condition: str) -> None:
    frame, label = next(iter(Scene(SceneSpec(condition, 0))))
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
    assert label in GESTURES


def test_script_labels_follow_motion_in_image_coordinates() -> None:
    rng = np.random.default_rng(0)
    states = list(
        itertools.islice(Script(rng, Motion(size=80.0, tremble=0.0), 640, 480, 30.0), 600)
    )
    seen = set()
    for prev, cur in itertools.pairwise(states):
        dx, dy = cur.x - prev.x, cur.y - prev.y
        if cur.label == "left":
            assert dx < 0 and abs(dx) > abs(dy)
        elif cur.label == "right":
            assert dx > 0 and abs(dx) > abs(dy)
        elif cur.label == "up":
            assert dy < 0 and abs(dy) > abs(dx)
        elif cur.label == "down":
            assert dy > 0 and abs(dy) > abs(dx)
        seen.add(cur.label)
    assert seen == set(GESTURES)


def test_stream_is_endless_labelled_and_deterministic() -> None:
    a = list(itertools.islice(synthetic_stream(3, 320, 240, 30.0), 5))
    b = list(itertools.islice(synthetic_stream(3, 320, 240, 30.0), 5))
    assert all(f.shape == (240, 320, 3) and f.dtype == np.uint8 for f, _ in a)
    assert all(np.array_equal(x[0], y[0]) for x, y in zip(a, b, strict=True))


def test_written_clip_reads_back_with_one_label_per_frame(tmp_path: Path) -> None:
    video = tmp_path / "clip_000.mp4"
    info = write_clip(SceneSpec("jpeg", 7), 45, video)
    cap = cv2.VideoCapture(str(video))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    with video.with_suffix(".csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert n == info.frames == 45
    assert [int(r["frame"]) for r in rows] == list(range(45))
    assert {r["label"] for r in rows} <= set(GESTURES)


def test_stream_renders_well_inside_the_30_fps_budget() -> None:
    """Rendering must leave the camera most of its 33 ms (measured ~2-6 ms per frame)."""
    import time

    frames = synthetic_stream(1)  # the slowest stream condition before the noise bank
    next(frames)
    times = []
    for _ in range(40):
        started = time.perf_counter()
        next(frames)
        times.append(time.perf_counter() - started)
    assert float(np.median(times)) <= 0.012, f"{1e3 * float(np.median(times)):.1f} ms/frame"
