"""The glove found by its own image inside a blob it merged with (appearance.py), and the
robust detector following a stroke made in front of a passing blue walker."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.appearance import GloveAppearance, moved_alone
from fogpilot.services.gesture.detector import RobustConfig, RobustDetector
from fogtest.glove_scene import GLOVE, WALKER, background, draw_hand, walker_frame


def _glove_mask(img: np.ndarray) -> np.ndarray:
    diff = cv2.absdiff(img, np.full_like(img, GLOVE))
    return cv2.inRange(diff.max(axis=2), 0, 40)


def _remembered(x: float, y: float) -> GloveAppearance:
    img = background()
    draw_hand(img, x, y)
    mask = _glove_mask(img)
    ys, xs = np.nonzero(mask)
    look = GloveAppearance()
    box = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
    look.remember(img, mask[box[1] : box[3], box[0] : box[2]], box, (x, y), frame=0)
    assert look.usable(0)
    return look


def test_the_glove_is_found_in_front_of_an_object_of_another_shade() -> None:
    look = _remembered(150.0, 120.0)
    img = background()
    cv2.ellipse(img, (160, 115), (40, 60), 0, 0, 360, WALKER, -1)  # the walker behind
    draw_hand(img, 156.0, 117.0)  # the glove moved by (6, -3) in front of it
    m = look.locate(img, 150.0, 120.0, size=24.0, speed=0.0, frame=1)
    assert m is not None
    assert abs(m.x - 156.0) <= 1.0 and abs(m.y - 117.0) <= 1.0
    assert m.ratio < 0.5


def test_on_an_object_of_the_glove_s_own_colour_nothing_is_distinct() -> None:
    img = background()
    cv2.circle(img, (150, 120), 14, GLOVE, -1)  # a uniform glove, no fingers
    mask = _glove_mask(img)
    ys, xs = np.nonzero(mask)
    look = GloveAppearance()
    box = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
    look.remember(img, mask[box[1] : box[3], box[0] : box[2]], box, (150.0, 120.0), frame=0)
    merged = background()
    cv2.ellipse(merged, (150, 120), (60, 80), 0, 0, 360, GLOVE, -1)  # a shirt of its colour
    cv2.circle(merged, (150, 120), 14, GLOVE, -1)
    assert look.locate(merged, 150.0, 120.0, size=25.0, speed=0.0, frame=1) is None
    assert look.last is not None and look.last.ratio > 0.5


def test_an_old_template_is_not_used() -> None:
    look = _remembered(150.0, 120.0)
    img = background()
    draw_hand(img, 150.0, 120.0)
    assert look.locate(img, 150.0, 120.0, 24.0, 0.0, frame=look.cfg.max_age + 1) is None
    assert look.locate(img, 150.0, 120.0, 24.0, 0.0, frame=look.cfg.max_age) is not None


def _script() -> list[tuple[float, tuple[float, float], str]]:
    """(walker x, glove centre, what the glove does): a stroke right to be known as the
    hand, a rest while the walker arrives behind it, a stroke up in front of the walker,
    a rest while the walker walks on."""
    out: list[tuple[float, tuple[float, float], str]] = []
    gx, gy = 240.0, 300.0
    for i in range(110):
        wx = -200.0 + 6.0 * i  # in from the left at 6 px/frame, behind the glove ~frame 75
        if 10 <= i < 20:
            gx += 12.0
            what = "right"
        elif 85 <= i < 95:
            gy -= 12.0
            what = "up"
        else:
            what = "rest"
        out.append((wx, (gx, gy), what))
    return out


def _run(cfg: RobustConfig) -> list[tuple[str, str, bool]]:
    det = RobustDetector(cfg=cfg)
    rows = []
    for wx, glove, what in _script():
        r = det.process(walker_frame(wx, glove))
        rows.append((what, r.raw, det.looked))
    return rows


def test_a_stroke_in_front_of_a_walker_is_seen_by_the_glove_s_image() -> None:
    # (the walker's own flat colour is not taken out here: with it, mover_colour.py,
    # the glove never merges with this walker of another shade; see below)
    rows = _run(RobustConfig(mover_colour=False))
    merged_up = [raw for what, raw, looked in rows if what == "up" and looked]
    assert merged_up, "the glove merged with the walker during its stroke up"
    assert "up" in [raw for what, raw, _ in rows if what == "up"]
    # and nothing but the glove's own stroke (reported to a frame after it): never the
    # walker's "right"
    assert {raw for _, raw, _ in rows[25:]} == {"none", "up"}
    # the same scene without the template: the stroke up is lost in the merged blob
    old = _run(RobustConfig(look=False, mover_colour=False))
    assert "up" not in [raw for what, raw, _ in old if what == "up"]
    # by default the walker's colour leaves the mask: the glove is never merged with it
    # and its stroke up is seen all the same, nothing else after the first stroke
    now = _run(RobustConfig())
    assert "up" in [raw for what, raw, _ in now if what == "up"]
    assert {raw for _, raw, _ in now[25:]} == {"none", "up"}


def _striped(shift: int) -> np.ndarray:
    """A blue car with darker stripes every 6 px, moved right by ``shift`` px."""
    img = background()
    cv2.rectangle(img, (60 + shift, 60), (260 + shift, 180), WALKER, -1)
    for x in range(60, 260, 6):
        cv2.line(img, (x + shift, 60), (x + shift, 180), (120, 50, 30), 2)
    return img


def test_a_piece_moving_with_the_object_around_it_did_not_move_alone() -> None:
    then, now = _striped(0), _striped(8)
    mask = np.zeros(then.shape[:2], np.uint8)
    mask[60:181, 60:261] = 255  # the car is glove-coloured: all of it in the mask
    ring = (16.0, 40.0)
    # a "glove" caught on the car, moved 8 px right with it
    assert not moved_alone(then, mask, now, (150.0, 120.0), (158.0, 120.0), ring, 50.0, 0.6)
    # a glove moved 8 px up in front of it: the car's stripes did not go up with it
    assert moved_alone(then, mask, now, (150.0, 120.0), (150.0, 112.0), ring, 50.0, 0.6)
    # a uniform object gives no evidence
    plain = background()
    cv2.rectangle(plain, (60, 60), (260, 180), WALKER, -1)
    assert moved_alone(plain, mask, plain, (150.0, 120.0), (158.0, 120.0), ring, 50.0, 0.6)
