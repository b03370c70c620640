"""A stroke under way carried through the glove's merge with a passing walker
(:mod:`.carry`, ``look_carry``)."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.carry import continues
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector

GLOVE = (150, 40, 10)  # BGR, a dark saturated blue (as test_appearance.py's)
WALKER = (190, 90, 70)  # a lighter, greyer blue shirt


def _background(h: int = 240, w: int = 320) -> np.ndarray:
    rng = np.random.default_rng(1)
    return np.clip(rng.normal(120, 4, (h, w, 3)), 0, 255).astype(np.uint8)


def _hand(img: np.ndarray, x: float, y: float) -> None:
    """A palm and four fingers (~24 px across at this scale), shaded."""
    cx, cy = int(x), int(y)
    cv2.ellipse(img, (cx, cy), (10, 12), 0, 0, 360, GLOVE, -1)
    for k, dx in enumerate((-8, -3, 2, 7)):
        cv2.rectangle(img, (cx + dx, cy - 22 + 2 * abs(k - 1)), (cx + dx + 3, cy - 8), GLOVE, -1)
    dark = tuple(int(0.7 * c) for c in GLOVE)
    cv2.line(img, (cx - 6, cy + 3), (cx + 6, cy + 3), dark, 2)


def test_a_fit_continues_a_stroke_only_along_it_at_speed() -> None:
    last = (100.0, 100.0)
    assert continues("right", last, (110.0, 101.0), 2.0, 1.4)
    assert not continues("right", last, (101.0, 100.0), 2.0, 1.4)  # too slow: it stopped
    assert not continues("right", last, (90.0, 100.0), 2.0, 1.4)  # back the other way
    assert not continues("right", last, (106.0, 108.0), 2.0, 1.4)  # off the stroke's axis
    assert continues("up", last, (99.0, 90.0), 2.0, 1.4)
    assert not continues("down", last, (99.0, 90.0), 2.0, 1.4)
    assert not continues("none", last, (110.0, 100.0), 2.0, 1.4)


def _frame(walker_x: float, glove: tuple[float, float]) -> np.ndarray:
    """640x480: a blue walker (drawn first, behind) and the glove."""
    img = cv2.resize(_background(), (640, 480), interpolation=cv2.INTER_NEAREST)
    cv2.ellipse(img, (int(walker_x), 300), (40, 70), 0, 0, 360, WALKER, -1)
    big = np.zeros((240, 320, 3), np.uint8)
    _hand(big, glove[0] / 2, glove[1] / 2)
    up = cv2.resize(big, (640, 480), interpolation=cv2.INTER_NEAREST)
    on = up.max(axis=2) > 0
    img[on] = up[on]
    return img


def _run(cfg: RobustConfig) -> list[tuple[str, str]]:
    """(what the glove does, raw) per frame: a stroke right (proven), a rest while a
    walker comes in from the right at 4 px/frame, a second stroke right whose glove joins
    the walker's blob at its third frame and goes on in front of it."""
    det = RobustDetector(cfg=cfg)
    gx, gy, wx = 240.0, 300.0, 900.0
    rows = []
    for i in range(140):
        what = "rest"
        if 20 <= i < 30:
            gx, what = gx + 12.0, "first"
        elif 100 <= i < 112:
            gx, what = gx + 14.0, "second"
        wx -= 4.0
        rows.append((what, det.process(_frame(wx, (gx, gy))).raw))
    return rows


def test_a_stroke_into_a_passer_s_blob_goes_on() -> None:
    # (mover_colour off: the walker's colour stays in the mask, so the glove merges)
    cfg = RobustConfig(mover_colour=False, look_carry=True)
    rows = _run(cfg)
    second = [raw for what, raw in rows if what == "second"]
    assert second.count("right") >= 6  # carried on in front of the walker
    assert {raw for _, raw in rows} == {"none", "right"}  # never the walker's "left"
    # without the rule the merge ended the stroke at its second frame: the debouncer
    # (3 frames) never confirmed it
    old = [raw for what, raw in _run(RobustConfig(mover_colour=False, look_carry=False))]
    assert old[100:112].count("right") < 3
