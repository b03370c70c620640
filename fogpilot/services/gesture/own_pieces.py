"""The glove's own components under its measurement window (``own_share``).

The track's blob is the set of connected components its window reaches
(:meth:`.detector.RobustDetector._follow`), and when their areas add up to more than
``grow`` times the hand's, the glove is taken to have merged with a blue object (a
walker passing over it): its stroke is ended and it is followed by its template or not
at all. During a stroke the window widens with the speed, and its corner reaches a
separate blob beside the glove (a walker or a still object a few px away): that blob's
area made the glove "merged" although nothing joined it, and the stroke it had just
started ended there (session-11 census: 24 strokes of the mixed and moving tuning sets
reported for one or two frames, then ended at such a "merge").

A blob of the glove lies in its window: the hand's own fragments (a glove cut by a learned
spot) fall wholly inside it, and a blue object that truly merged with the glove is one
connected component with it. So during a stroke a separate component with only an edge
in the window (less than ``share`` of its area) is someone else's, and is not counted.
Not at rest: there the pieces of a speckle cloud (a dim, large blue object) around a
track on its edge kept it "merged", ambiguous, and counted alone they let its edge's
creep start a stroke (tuning seed 2101 clip 2: two wrong "left").
"""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.types import Image


def own_ids(
    labels: Image, stats: Image, ids: Image, box: tuple[int, int, int, int], share: float
) -> Image:
    """The components ``ids`` (labels > 0 inside ``box`` = x0, y0, x1, y1 of the label
    image ``labels``; cv2 ``stats`` rows by label) with at least ``share`` of their area
    inside the box, and always the one with the most pixels there."""
    if len(ids) < 2 or share <= 0:
        return ids
    x0, y0, x1, y1 = box
    counts = np.bincount(labels[y0:y1, x0:x1].ravel(), minlength=int(ids.max()) + 1)[ids]
    areas = stats[ids, 4]
    keep = counts >= share * areas
    keep[int(np.argmax(counts))] = True
    out: Image = ids[keep]
    return out
