"""An object apart from the glove is no clutter around it.

A stroke's onset (and the report of a hand raised back into view) needs the glove to
stand alone: little glove-coloured foreground in a ring out to ``clutter_reach`` hand
sizes around it (:meth:`RobustDetector._isolated`), so that a fragment in a cloud of
noise or a ghost left by the arm gives no direction. A blue bag, car or shirt that
merely reaches into that ring, a blob of its own at least the glove's size that touches
nowhere near the glove's window, is not such a cloud; counted as clutter it blocked every
onset while it was near (tuning seed 962 clip 40, ``mixed``: a hand raised back into
view beside a passing blue bag, its stroke held back and then refused). With ``apart``
its pixels in the ring are not counted.
"""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)


def apart_pixels(labels: Image, stats: Image, ring: Box, window: Box, min_area: float) -> int:
    """Pixels inside ``ring`` of the components (cv2 ``labels``/``stats``) of at least
    ``min_area`` px whose bounding box stays clear of ``window`` by one px."""
    x0, y0, x1, y1 = ring
    wx0, wy0, wx1, wy1 = window
    crop = labels[y0:y1, x0:x1]
    total = 0
    for i in np.unique(crop):
        if i <= 0:
            continue
        bx, by, bw, bh, area = (int(v) for v in stats[i, :5])
        if area < min_area:
            continue
        if bx <= wx1 and by <= wy1 and bx + bw >= wx0 and by + bh >= wy0:
            continue  # it reaches to the glove's window: maybe the glove's own, or merging
        total += int(cv2.countNonZero((crop == i).astype(np.uint8)))
    return total
