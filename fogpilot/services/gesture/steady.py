"""How long a pixel has matched the background: a count that a lone miss halves.

A pixel becomes known background once it has matched the background for ``bg_static``
frames (:mod:`.background`). Counted in a row, one frame's miss starts it over; a still
pixel then misses now and then without anything covering it: a bright one in a dim,
noisy scene (the noise threshold comes from the median difference, which the dark
pixels, their noise clipped at black, keep low), or every pixel for a frame or two when
a blue car coming into view shifts the whole-frame brightness gain. A light-blue shirt
behind a resting glove in a dim ``mixed`` clip (tuning seed 962 clip 12) never became
known that way before the glove's track covered it, and merged with the glove for the
rest of the clip: every stroke was lost.

With ``leak`` a miss halves the count instead of clearing it: a pixel that matches
almost every frame reaches the count, and one that something covers (misses frame after
frame) is back at zero within a few frames (20 -> 0 in five), as before.
"""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.types import Image


def ones_where(mask: Image) -> Image:
    """1 where the 0/255 ``mask`` is set, else 0 (uint8): ``cv2.add(count, ones_where(m))``
    is ``cv2.add(count, 1, mask=m)`` without the copy and the masked pass (~3x cheaper)."""
    out: Image = cv2.threshold(mask, 0, 1, cv2.THRESH_BINARY)[1]
    return out


def matched_for(stable: Image, match: Image, free: Image, leak: bool) -> Image:
    """The count (uint8) after one more frame: +1 where ``match`` and ``free`` (0/255
    masks; not learned: kept), and where no match 0, or half the count with ``leak``."""
    grown: Image = cv2.add(stable, ones_where(free))
    kept: Image = cv2.bitwise_and(grown, match)
    if not leak:
        return kept
    # where it matched, the count kept (grown or frozen) is at least half the old one;
    # where it did not, it is 0: the larger of the two is the rule in one pass
    out: Image = cv2.max(kept, np.right_shift(stable, 1))
    return out
