"""A hand raised back into view (the ``leave`` condition): fingertips that come in over
the border as separate blobs, the border it came in through, and a report of its inward
stroke early enough to land inside the stroke's 0.5 s grace."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.detector import RobustConfig, RobustDetector

BLUE = (170, 60, 20)  # BGR, a saturated blue


def _hand(img: np.ndarray, x: float, y: float) -> None:
    """A glove: a palm and four fingers pointing up, gaps between them (at the analysis
    scale the gaps stay open, so fingertips over the border are separate blobs)."""
    cx, cy = int(x), int(y)
    cv2.ellipse(img, (cx, cy + 10), (46, 28), 0, 0, 360, BLUE, -1)
    for k, tip in enumerate((34, 48, 42, 28)):  # px above the centre, the middle longest
        fx = cx - 45 + 26 * k
        cv2.rectangle(img, (fx, cy - tip), (fx + 12, cy + 5), BLUE, -1)


def _frame(p: tuple[float, float] | None) -> np.ndarray:
    rng = np.random.default_rng(0)
    img = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    if p is not None:
        _hand(img, *p)
    return img


def _min_jerk(a: float, b: float, n: int) -> list[float]:
    return [a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5) for s in np.linspace(0, 1, n + 1)[1:]]


def _tremble(p: tuple[float, float], n: int) -> list[tuple[float, float]]:
    return [(p[0] + 2.0 * np.sin(i * 2.1), p[1] + 2.0 * np.cos(i * 1.7)) for i in range(n)]


def _leave_and_return(cfg: RobustConfig, back_x: float = 420.0) -> tuple[list[str], int, int]:
    """Stroke right, drop out through the bottom, come back up at ``back_x``. Returns
    the raw directions, the first frame of the return stroke and its length."""
    path: list[tuple[float, float] | None] = list(_tremble((200.0, 240.0), 30))
    path += [(x, 240.0) for x in _min_jerk(200.0, 300.0, 12)] + _tremble((300.0, 240.0), 25)
    path += [(300.0, y) for y in _min_jerk(240.0, 560.0, 12)] + [None] * 20
    back, n = len(path), 14
    path += [(back_x, y) for y in _min_jerk(560.0, 300.0, n)] + _tremble((back_x, 300.0), 30)
    det = RobustDetector(cfg=cfg)
    return [det.process(_frame(p)).raw for p in path], back, n


def test_a_hand_raised_back_in_fingertips_first_gives_its_up_stroke() -> None:
    raws, back, _ = _leave_and_return(RobustConfig())
    assert "right" in raws[:back] and "down" in raws[:back]
    late = raws[back:]
    assert "up" in late and not {"left", "right", "down"} & set(late)


def test_fingertips_joining_at_the_border_are_not_a_merge_with_a_distractor() -> None:
    """Taken for a merge, the track was held where the first fingertip appeared (no
    direction while merged) and the hand was lost: no up stroke at all. (The fingertips
    moving under the window the track is acquired with are its own from the start,
    ``acquire_fragments``: off as well here, so that the joining is a merge. So is
    ``challenge_speck_suspect``: the held fingertip, a fraction of the hand, would then
    give way to the rest of the hand, suspect as it is, and the stroke come back.)"""
    cfg = RobustConfig(enter_grow=False, acquire_fragments=False, challenge_speck_suspect=False)
    raws, back, _ = _leave_and_return(cfg)
    assert "up" not in raws[back:]


def test_the_return_stroke_is_reported_as_it_ends_not_once_the_hand_stood_still() -> None:
    prompt, back, n = _leave_and_return(RobustConfig())
    still, _, _ = _leave_and_return(RobustConfig(reentry_prompt=False))
    first = prompt[back:].index("up")
    # the debouncer confirms on the 3rd frame of it: the command comes <= 8 frames
    # after the stroke (well inside its 15-frame grace) ...
    assert first + 2 <= n + 8
    # ... and earlier than when waiting for the object to stand still
    assert "up" in still[back:] and still[back:].index("up") > first


def test_a_hand_raised_back_in_near_a_corner_uses_the_border_it_came_through() -> None:
    """Raised back in 65 px from the left edge (its fingers 20 px from it), the glove is
    nearer the left border than the bottom one it rose through once it is wholly in
    view: the nearest-border rule took it for an object coming in from the left."""
    raws, back, _ = _leave_and_return(RobustConfig(), back_x=65.0)
    assert "up" in raws[back:]
    old, _, _ = _leave_and_return(RobustConfig(reentry_sides=False), back_x=65.0)
    assert "up" not in old[back:]


def test_a_hand_raised_back_in_gives_its_up_stroke_with_the_fast_association_too() -> None:
    """``objects_fast_reach`` (.fast_match) keeps the returning hand one object from
    the border on; its held-back stroke is then reported against the proven hand's size
    (``reentry_proven``), which the stroke before it left taught."""
    cfg = RobustConfig(objects_fast_reach=1.5)
    raws, back, _ = _leave_and_return(cfg)
    assert "right" in raws[:back]
    late = raws[back:]
    assert "up" in late and not {"left", "right", "down"} & set(late)
