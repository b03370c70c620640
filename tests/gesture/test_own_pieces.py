"""The glove's own components under its window (:mod:`.own_pieces`, ``own_share``): a
separate blob whose edge the window reaches is not the glove's, so it makes no merge."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogpilot.services.gesture.own_pieces import own_ids
from fogtest.disc_scene import BLUE, disc_frame


def _components(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask, 8, cv2.CV_32S)
    return labels, stats


def test_a_blob_with_only_its_edge_in_the_window_is_not_counted() -> None:
    mask = np.zeros((100, 200), np.uint8)
    mask[40:60, 40:60] = 255  # the glove, inside the window
    mask[30:70, 72:150] = 255  # a walker beside it: only its left edge in the window
    labels, stats = _components(mask)
    box = (30, 30, 80, 70)  # the window: x0, y0, x1, y1
    glove, walker = int(labels[50, 50]), int(labels[50, 100])
    ids = np.array(sorted((glove, walker)))
    assert own_ids(labels, stats, ids, box, 0.3).tolist() == [glove]
    assert own_ids(labels, stats, ids, box, 0.0).tolist() == ids.tolist()  # off: all


def test_fragments_inside_the_window_and_a_lone_blob_are_kept() -> None:
    mask = np.zeros((100, 200), np.uint8)
    mask[40:60, 40:48] = 255  # a glove cut in two by a learned spot
    mask[40:60, 52:60] = 255
    labels, stats = _components(mask)
    box = (30, 30, 80, 70)
    assert own_ids(labels, stats, np.array([1, 2]), box, 0.3).tolist() == [1, 2]
    assert own_ids(labels, stats, np.array([2]), box, 0.3).tolist() == [2]


def test_the_blob_with_most_pixels_in_the_window_is_always_kept() -> None:
    mask = np.zeros((100, 300), np.uint8)
    mask[20:80, 50:250] = 255  # a big blob, a tenth of it in the window
    mask[10:14, 60:64] = 255  # a speck
    labels, stats = _components(mask)
    box = (40, 0, 70, 90)
    ids = np.array(sorted({int(labels[50, 100]), int(labels[12, 62])}))
    kept = own_ids(labels, stats, ids, box, 0.3).tolist()
    assert int(labels[50, 100]) in kept


def _stroke_beside_walker(cfg: RobustConfig) -> list[str]:
    """A glove strokes right (proven), rests, and strokes right again while a blue walker
    comes the other way just above its path, a few px clear of it: that stroke's raw
    directions."""
    det = RobustDetector(cfg=cfg)
    x, y, wx = 150.0, 240.0, 340.0

    def frame(walker: float | None) -> np.ndarray:
        img = disc_frame(x, y)
        if walker is not None:
            cv2.rectangle(img, (int(walker), 150), (int(walker) + 200, 206), BLUE, -1)
        return img

    for _ in range(10):
        det.process(disc_frame(None, 0.0))
    for _ in range(30):
        det.process(frame(None))
    for _ in range(8):
        x += 10.0
        det.process(frame(None))
    for _ in range(30):
        det.process(frame(None))
    raws = []
    for v in (4.0, 10.0, 16.0, 20.0, 20.0, 16.0, 10.0, 4.0):
        x += v
        wx -= 12.0
        raws.append(det.process(frame(wx)).raw)
    return raws


def test_a_walker_beside_the_stroke_does_not_end_it() -> None:
    assert _stroke_beside_walker(RobustConfig(own_share=0.3)).count("right") >= 3
    # counting the walker the window's corner reaches, the glove "merged" and its
    # stroke ended after one frame: no command
    assert _stroke_beside_walker(RobustConfig(own_share=0.0)).count("right") < 3
