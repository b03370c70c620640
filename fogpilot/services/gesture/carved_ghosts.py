"""A passing object's colour is no ghost (``ghost_not_carved``, :mod:`.ghosts`).

A ghost (a blue object uncovered by the arm or the hand) is learned as background at
once: glove-coloured, different from the background and unchanged for ``bg_ghost``
frames, on a followed object that stood still for as long, or on no followed object at
all (a speck below the smallest blob). A uniformly coloured walker's inside does not
change from frame to frame while it walks; the object check kept it out of the ghosts
(:meth:`.detector.RobustDetector._on_still_objects`). But a walker big enough is taken
out of the mask by its own colour (:mod:`.mover_colour`) before the blobs are labelled:
its pixels then lie on no followed object, and the ghost rule learned the walker as
background wherever it touched the boxes the tracked glove had been in, then the glove
that rested in front of the learned walker (the same hue) with it: the glove vanished
from the mask and its next strokes were missed (tuning seed 157000 clip_026, mixed:
thousands of walker pixels learned in frames 59-110, the resting glove with them).

The pixels taken out as a passing object's colour in the previous frame, and the px
around them it may have moved by since, are therefore no ghost candidates, and their
count of unchanged frames starts again (left counting, the whole walker became a ghost
the first frame it was not taken out). And a blob that is new where they were
(``carved_pieces``) is a piece of that object, suspect (:mod:`.objects`): kept out of the
ghosts, a walker that was not taken out for a frame came back as a new, calm object in
mid-view and made a stroke (tuning seed 600 clip_012, a "right").

Both OFF by default: together, on tuning seeds 151000 + 157000 and 982/983 they found
more strokes and removed 2 wrong commands, but on seed 600 clip_002 a resting glove that
a walker's colour had been carved out of filled out again into an "up" (see the
``RobustConfig`` comment for the figures).
"""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image


def taken_out(before: Image, after: Image) -> Image:
    """0/255: the mask pixels (``before``) that taking a passing object's colour out left
    unset (``after``)."""
    out: Image = cv2.bitwise_and(before, cv2.bitwise_not(after))
    return out


def carved_reach(carved: Image | None, reach: int) -> Image | None:
    """0/255: last frame's carved pixels grown by ``reach`` px (the object's motion in a
    frame), no ghost candidates this frame; None when nothing was carved or ``reach`` < 0
    (off)."""
    if carved is None or reach < 0 or not cv2.countNonZero(carved):
        return None
    if reach == 0:
        return carved
    out: Image = cv2.dilate(carved, np.ones((2 * reach + 1, 2 * reach + 1), np.uint8))
    return out


def on_mask(mask: Image | None, x: float, y: float) -> bool:
    """Whether (x, y) (px) lies on a set pixel of ``mask`` (False without one)."""
    if mask is None:
        return False
    h, w = mask.shape[:2]
    xi, yi = int(x), int(y)
    return 0 <= xi < w and 0 <= yi < h and bool(mask[yi, xi])
