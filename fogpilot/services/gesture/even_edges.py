"""An onset's blob moved as a whole: both edges across the stroke by similar amounts
(``onset_even``, :meth:`.detector.RobustDetector._classify`).

The onset's translation check (``onset_translate``) asks both edges of the glove's blob
to have moved with its centre by a fraction of the centre's shift. A resting glove that
fills out again (a walker's colour carved out of its fingers, then no longer) grows at
one edge by a sixth of a hand while its centre moves 2 px: the other edge's one-pixel
jitter passed that check, and the filling-out was an "up" (tuning seed 600 clip_002). A
stroke carries both edges alike (motion blur stretches the leading one somewhat); a
blob that grows moves one of them. So the edge that moved less must have moved at least
``frac`` of the one that moved more, in the stroke's direction.
"""

from __future__ import annotations

from collections.abc import Sequence

Box = tuple[int, int, int, int]  # x0, y0, x1, y1


def moved_evenly(boxes: Sequence[Box], direction: str, frac: float) -> bool:
    """Whether the first and last of ``boxes`` (the blob over the baseline) moved both
    edges across ``direction`` its way, the lesser by at least ``frac`` of the greater.
    True without two boxes (nothing to judge) or for no direction."""
    if direction == "none" or len(boxes) < 2 or frac <= 0:
        return True
    (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = boxes[0], boxes[-1]
    if direction in ("left", "right"):
        sign = 1 if direction == "right" else -1
        a, b = sign * (bx0 - ax0), sign * (bx1 - ax1)
    else:
        sign = 1 if direction == "down" else -1
        a, b = sign * (by0 - ay0), sign * (by1 - ay1)
    lo, hi = min(a, b), max(a, b)
    return hi <= 0 or lo >= frac * hi
