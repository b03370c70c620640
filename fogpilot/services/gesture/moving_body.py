"""No onset from a piece of a moving blue body (``onset_body``).

A hand's stroke moves the glove and the arm; the arm is not glove-coloured, so the
glove-coloured pixels that move are the glove's own, inside the window the track
measures it with. A piece of a passing car or walker is a window into a larger body of
the same blue that moves with it: the background model half learned the body (a car
that stood, a dark walker over a dark wall), so only a hand-sized patch of it is in the
glove mask, and that patch, born inside the view on the move or cut by the learned part
as it goes, "strokes" with the body before its object is suspect. Its colour mask (the
glove colour alone, before the background and the opening) still joins it to the rest of
the body, and the frame difference shows that rest moving.

So an onset needs the glove-coloured components the track's window touches to move
little outside that window: at most ``onset_body`` times the track's area of their
pixels moving there (:func:`body_moving`).

Measured on tuning seed 5300 (mixed) at the onsets of the main detector (c12b4bd):
clip 11 frame 96, a "right" of a crescent of a dark car body beside its wheel, born in
view moving, 0.42 of the proven hand's area, while the hand rested: 6.6 track areas of
the body moving outside the window; clip 11 frame 154, a "right" of a patch of the same
car cut by its learned part (the patch's own trailing edge moved, its leading edge not;
a speck reached the window at the leading side): 5.0; the correct onsets of that set
0 to 1.9 (a dim clip's glove, its noisy colour mask reaching a blue wall). Figures
over every shared set: see ``RobustConfig.onset_body``.
"""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image


def body_moving(colour: Image, motion: Image, box: tuple[int, int, int, int]) -> int:
    """Pixels of the ``colour`` mask's components that reach into ``box`` (x0, y0, x1, y1,
    end exclusive) lying outside it and set in ``motion`` (both masks the same shape,
    non-zero = set): the moving rest of the blue body the window sits on."""
    x0, y0, x1, y1 = box
    h, w = colour.shape[:2]
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if x1 <= x0 or y1 <= y0:
        return 0
    if not cv2.countNonZero(colour[y0:y1, x0:x1]):
        return 0
    n, labels = cv2.connectedComponents((colour > 0).astype(np.uint8), connectivity=8)
    ids = np.unique(labels[y0:y1, x0:x1])
    ids = ids[ids > 0]
    if len(ids) == 0:
        return 0
    moving = (motion > 0) & np.isin(labels, ids)
    inside = int(np.count_nonzero(moving[y0:y1, x0:x1]))
    return int(np.count_nonzero(moving)) - inside


def on_moving_body(moving_px: int, area: float, limit: float) -> bool:
    """Whether ``moving_px`` (:func:`body_moving`) exceed ``limit`` times the track's
    ``area`` (px^2): the track sits on a piece of a moving body (``limit`` 0: never)."""
    return limit > 0 and moving_px > limit * max(area, 1.0)
