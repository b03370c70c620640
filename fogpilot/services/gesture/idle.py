"""A track that went nowhere: its centre stayed near one spot for the last second.

The background is not learned under the confirmed track (its freeze box), except under a
still track that never made a stroke: that may be a blue object acquired by mistake, and
learning it lets the track go. "Still" is a spread of the last second's centres below a
quarter of the track's size; on a still blue flag speckled by a dim scene's noise and
JPEG blocks, the mask's pieces come and go and the centre jitters by a quarter size or
more, so the track was never still, its freeze box kept the flag from being learned, and
the track stayed on it for the whole clip while the glove stroked elsewhere (tuning seed
1201 clip 9, mixed: flicker + dim + jpeg, 8 strokes, the track on the flag from frame 6).
A hand that has not stroked yet and is about to does not stay within half its size of one
spot for a second: a stroke moves it by one to several sizes in well under a second.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def went_nowhere(
    recent: Sequence[tuple[float, float]], full: int, size: float, reach: float
) -> bool:
    """True when ``recent`` (the track's last centres, (x, y) px, at most ``full`` of
    them) is full and every centre lies within ``reach`` times ``size`` (px) of their
    mean along each axis. ``reach`` 0: never."""
    if reach <= 0 or full < 2 or len(recent) < full:
        return False
    pts = np.asarray(recent, np.float64)
    spread = float(np.max(np.abs(pts - pts.mean(axis=0))))
    return spread < reach * size
