"""A glove-coloured disc on a quiet grey frame: the scene of the onset guard tests."""

from __future__ import annotations

import cv2
import numpy as np

BLUE = (170, 60, 20)  # BGR, a saturated blue


def disc_frame(x: float | None, y: float) -> np.ndarray:
    """640x480 grey noise with a 30 px blue disc at (x, y); no disc when ``x`` is None."""
    rng = np.random.default_rng(0)
    img = np.clip(rng.normal(120, 6, (480, 640, 3)), 0, 255).astype(np.uint8)
    if x is not None:
        cv2.circle(img, (int(round(x)), int(round(y))), 30, BLUE, -1)
    return img


def proven_at(x: float, y: float) -> tuple[list[tuple[float | None, float]], float]:
    """The disc's path to a proven glove resting at (x', y), x' = ``x`` + 80: 10 empty
    frames, a rest, a stroke right wholly in view (its size then remembered), a rest.
    Returns the path (``disc_frame`` arguments per frame) and x'."""
    pts: list[tuple[float | None, float]] = [(None, 0.0)] * 10
    pts += [(x, y)] * 30
    for _ in range(8):  # a stroke to the right, wholly in view
        x += 10.0
        pts.append((x, y))
    pts += [(x, y)] * 30
    return pts, x
