"""Fragments of one glove at acquisition.

A glove whose middle is known background (it rested there while the background was
learned, or a ghost rule took part of it) is cut into several blobs by the mask. The
track is acquired on the best of them; the others under the same hand-sized window that
move as well (their pixels change: the glove is moving off its resting spot) are pieces
of the same glove. The merge test (a track's blob that takes in another blob of the
previous frame is merged with a distractor) must count them as the track's own from the
first frame: otherwise the pieces joining as the glove moves on read as a merge, the
track is held there and the hand is lost (tuning seed 710 clip 14, ``bg_ghost`` on: 4 of
8 strokes). A still blob under the window (a blue book the glove is beside, not known
background yet) stays another object: its joining is a merge. From the second frame on
the track counts every component under its window as its own
(:meth:`RobustDetector._follow`).
"""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.types import Image


def labels_in(labels: Image) -> Image:
    """The distinct values of a (region of a) label image, ascending, as ``np.unique``
    gives them, from a count of each label (no sort or hash: ~4x cheaper on a hand's
    window)."""
    out: Image = np.flatnonzero(np.bincount(labels.ravel()))
    return out


def moving_pieces(
    labels: Image,
    stats: Image,
    motion: Image,
    win: tuple[int, int, int, int],
    own: int,
    min_moving: float,
) -> set[int]:
    """``own`` and the components (``labels``/``stats``: cv2 connected components) under
    the window ``win`` (x0, y0, x1, y1) with at least ``min_moving`` of their pixels set
    in ``motion`` (0/255, same shape)."""
    x0, y0, x1, y1 = win
    out = {own}
    for i in labels_in(labels[y0:y1, x0:x1]):
        if i <= 0 or i == own:
            continue
        bx, by, bw, bh, area = (int(v) for v in stats[i, :5])
        piece = labels[by : by + bh, bx : bx + bw] == i
        moving = np.count_nonzero(motion[by : by + bh, bx : bx + bw][piece])
        if moving >= min_moving * area:
            out.add(int(i))
    return out
