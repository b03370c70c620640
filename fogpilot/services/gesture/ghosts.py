"""Where a ghost can be: pixels the tracked glove covered a moment ago.

A ghost (a blue object covered while the background was learned, uncovered later) that
hurts the track is the one the glove leaves behind: the spot where it rested at the
start, learned as background, uncovered as it moves off. Its pixels lay under the
tracked glove (its freeze box) a moment before they became still and different. The
rim of a glove resting untracked since the first frame also stays still and slightly
different from the background that learned it; taken for a ghost it was learned too,
the resting glove was cut into pieces and the remembered hand size locked onto a piece
(all-conditions seed 600 clip 14, clean: a stroke lost). No track covered that rim.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from fogpilot.services.gesture.types import Image


def covered_by(shape: tuple[int, int], boxes: Iterable[tuple[int, int, int, int] | None]) -> Image:
    """0/255 mask of the union of the boxes (x0, y0, x1, y1, end exclusive; None: none)."""
    out: Image = np.zeros(shape, np.uint8)
    for b in boxes:
        if b is not None:
            out[b[1] : b[3], b[0] : b[2]] = 255
    return out
