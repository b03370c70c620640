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
