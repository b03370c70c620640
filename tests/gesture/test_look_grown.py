"""A proven glove whose blob grows past the hand's size by itself (a still blue object
uncovered beside it, never learned as background) is followed by its own image
(``look_grown``), not dropped and re-acquired on the joined mass."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogtest.glove_scene import background, draw_hand

BRIGHT = (250, 67, 17)  # the same hue and saturation, brighter: one blob with the glove


def _script() -> list[tuple[tuple[float, float], bool, str]]:
    """(glove centre at 320x240, object shown, what the glove does): a stroke right
    proves the hand; at rest, a bright blue object appears touching its right side (as
    when the arm uncovers it); the glove then strokes up, out of the joined blob."""
    out: list[tuple[tuple[float, float], bool, str]] = []
    gx, gy = 120.0, 150.0
    for i in range(110):
        if 10 <= i < 20:
            gx += 6.0
            what = "right"
        elif 75 <= i < 85:
            gy -= 6.0
            what = "up"
        else:
            what = "rest"
        out.append(((gx, gy), i >= 40, what))
    return out


def _frame(glove: tuple[float, float], shown: bool) -> np.ndarray:
    img = background()
    if shown:  # right of where the glove rests (x 180), about 1.4 hands' area
        cv2.rectangle(img, (190, 132), (212, 168), BRIGHT, -1)
    draw_hand(img, *glove)
    return cv2.resize(img, (640, 480), interpolation=cv2.INTER_NEAREST)


def _run(cfg: RobustConfig) -> tuple[list[tuple[str, str]], list[bool]]:
    det = RobustDetector(cfg=cfg)
    rows: list[tuple[str, str]] = []
    kept: list[bool] = []  # the track of the frame before is still the track
    for glove, shown, what in _script():
        before = det.track
        r = det.process(_frame(glove, shown))
        rows.append((what, r.raw))
        kept.append(before is not None and det.track is before)
    return rows, kept


def test_a_glove_joined_by_an_uncovered_object_is_followed_by_its_image() -> None:
    rows, kept = _run(RobustConfig())
    assert "right" in [raw for what, raw in rows[:25] if what == "right"]
    assert all(kept[30:75]), "the proven track lives through the object's appearance"
    assert "up" in [raw for what, raw in rows if what == "up"]
    assert {raw for _, raw in rows[25:]} <= {"none", "up"}  # nothing but the glove's stroke
    # without the rule the grown track is dropped where the object appears
    _, old_kept = _run(RobustConfig(look_grown=False))
    assert not all(old_kept[30:75])
