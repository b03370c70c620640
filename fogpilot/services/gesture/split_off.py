"""The glove stroking off the blue object it rested on at the start (``split_off``).

Before the background is known every blue pixel is foreground, so a glove resting
against a still book, flag or shirt at the start of a clip is one blob with it, and the
track acquired then (``Track.blind``) sits on the merged mass. That mass teaches its
size as the seen hand's (a book's 3600-5800 px^2 against the glove's 1200-1400, seeds
1200 clips 7 and 12); the track freezes the object under it, so it is never learned;
and when the glove strokes away it is a blob a quarter to a third of the track's, not
the size the challenge rules ask of a challenger, and the track stays on the object
(tuning census, session 13: the first one or two strokes of such clips missed, the track
"elsewhere"; the evidence switch comes only once the glove rests again).

What tells the two apart is the split itself: a still object does not throw off a
moving piece, a hand does leave what it rested on. So a blob this frame that was
mostly the track's own blob last frame (its pixels were labelled as one of the track's
components), a fraction of that blob's area, moving (most of its pixels changed), not
suspect and no passer, takes the track from a blind track that never made a stroke
while no proven hand is remembered. The mass's size was no hand's: the seen size it
taught is forgotten, and the new track is judged by every onset guard as a fresh one
(with nothing known of the hand its first stroke must come from rest, the split being
its object's appearing: ``prove_from_rest``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)


def union_box(stats: Sequence[Sequence[int]]) -> Box | None:
    """The box around components given as cv2 stats rows (x, y, w, h, area)."""
    if not stats:
        return None
    x0 = min(r[0] for r in stats)
    y0 = min(r[1] for r in stats)
    x1 = max(r[0] + r[2] for r in stats)
    y1 = max(r[1] + r[3] for r in stats)
    return (x0, y0, x1, y1)


def splits_off(
    x: float,
    y: float,
    area: float,
    moving: float,
    age: int,
    track_area: float,
    box: Box | None,
    band: tuple[float, float],
    least_moving: float,
    young: int,
) -> bool:
    """Whether a blob centred at (``x``, ``y``) of ``area`` px^2, ``moving`` of whose
    pixels changed, followed for ``age`` frames, is a piece leaving the track's blob
    (``track_area`` px^2 and ``box`` last frame): within ``band`` of its area, new
    (``young`` frames at most), mostly moving and its centre on that box, widened by
    the piece's own size (a stroke carries it a hand size in a frame or two)."""
    if box is None or track_area <= 0 or age > young or moving < least_moving:
        return False
    if not band[0] * track_area <= area <= band[1] * track_area:
        return False
    m = math.sqrt(max(area, 1.0))
    return box[0] - m <= x <= box[2] + m and box[1] - m <= y <= box[3] + m
