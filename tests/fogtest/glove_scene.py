"""A small shaded glove on a noisy grey background, and a blue walker passing it: the
scenes the template (appearance), look-grown and carry tests draw, in one place."""

from __future__ import annotations

import cv2
import numpy as np

GLOVE = (150, 40, 10)  # BGR, a dark saturated blue
WALKER = (190, 90, 70)  # a lighter, greyer blue shirt


def background(h: int = 240, w: int = 320) -> np.ndarray:
    rng = np.random.default_rng(1)
    return np.clip(rng.normal(120, 4, (h, w, 3)), 0, 255).astype(np.uint8)


def draw_hand(img: np.ndarray, x: float, y: float, colour: tuple[int, int, int] = GLOVE) -> None:
    """A palm and four fingers (~24 px across at 320x240), shaded."""
    cx, cy = int(x), int(y)
    cv2.ellipse(img, (cx, cy), (10, 12), 0, 0, 360, colour, -1)
    for k, dx in enumerate((-8, -3, 2, 7)):
        cv2.rectangle(img, (cx + dx, cy - 22 + 2 * abs(k - 1)), (cx + dx + 3, cy - 8), colour, -1)
    dark = tuple(int(0.7 * c) for c in colour)
    cv2.line(img, (cx - 6, cy + 3), (cx + 6, cy + 3), dark, 2)


def walker_frame(
    walker_x: float,
    glove: tuple[float, float],
    *,
    walker_y: int = 240,
    axes: tuple[int, int] = (70, 130),
    walker: tuple[int, int, int] = WALKER,
) -> np.ndarray:
    """640x480: a blue walker (an ellipse, drawn first: behind) and the glove in front of
    it, drawn at 320x240 and scaled up (``glove`` is its centre at 640x480)."""
    img = cv2.resize(background(), (640, 480), interpolation=cv2.INTER_NEAREST)
    cv2.ellipse(img, (int(walker_x), walker_y), axes, 0, 0, 360, walker, -1)
    big = np.zeros((240, 320, 3), np.uint8)
    draw_hand(big, glove[0] / 2, glove[1] / 2)
    up = cv2.resize(big, (640, 480), interpolation=cv2.INTER_NEAREST)
    on = up.max(axis=2) > 0
    img[on] = up[on]
    return img
