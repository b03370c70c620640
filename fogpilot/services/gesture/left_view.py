"""Onset guards against a track left on something that is not the hand.

* **Crept** (``onset_crept``): a track that drifted steadily for ``onset_drift`` frames
  (:mod:`.drift`) gets no onset for as many frames after, unless it stood still: a hand
  starts its strokes from rest. The drift run itself starts again at a turn, and a car
  fragment's centre wobbling across its travel turned it; the "stroke" came in the
  next frame.
* **One fit** (``onset_one_fit``): over the stroke's baseline the track's centre must
  come from one kind of measurement, its blob (mean shift) or the glove's template
  inside a merged blob (:mod:`.appearance`), not both: the offset between the two fits
  is no motion of anything (a template first fitting on a walker's piece beside the
  glove read a "left").
* **Steady borders** (``onset_border_steady``): over the baseline the blob touched the
  same borders: coming off a border (the hand's part of a blob leaving the view, a car
  piece beside it staying) or onto one changes which of its parts are seen, and its
  centre moves with that whatever the object does.
"""

from __future__ import annotations

from collections.abc import Iterable

from fogpilot.schemas.messages import Gesture
from fogpilot.services.gesture.drift import Drift


def still_crept(left: int, drift: Drift, frames: int) -> int:
    """Frames the "crept" block still holds after this frame: ``frames`` while
    ``drift`` has run that long (0: never), then one fewer a frame (a turn starts the
    run again without a rest; it needs as many frames to build up again), and none once
    it has stood still (``rest`` frames below its speed)."""
    if drift.drifting(frames):
        return frames
    if drift.still >= drift.cfg.rest:
        return 0
    return max(left - 1, 0)


def one_fit(looks: Iterable[bool]) -> bool:
    """Whether the baseline's centres (per frame: found by the template) are all of one
    kind of measurement."""
    kinds = set(looks)
    return len(kinds) <= 1


def same_borders(borders: Iterable[frozenset[Gesture]]) -> bool:
    """Whether the blob touched the same borders in each frame of the baseline."""
    return len(set(borders)) <= 1
