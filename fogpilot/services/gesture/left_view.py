"""Onset guards against a track left on something that is not the hand.

* **Never seen at rest** (``onset_rested``): a hand rests between its strokes, so a
  track on the glove has seen one of its blobs (followed by :mod:`.objects`) stand
  still since it was acquired. A track acquired on a blob born in view already moving
  (the speckled roof or rear of a passing car that the background half learned, its
  pieces a new object every few frames) has not: that piece's ``restless`` flag
  (suspect) comes only after several frames of steady motion, and the track made its
  "stroke" before that. (The glove's own blob becomes a new object after a merge and
  may stroke at once: the track saw it at rest before, so only the track's whole
  history, not the object's, tells.)
* **Left the view** (``onset_after_leave``): a track that reached a border it then
  touched still at a stroke's speed (``leave_fast`` onset speeds, outward) followed a
  hand leaving the view (a hand that ends its stroke in view has slowed down by then:
  raised to the top of the view it strokes along the border). What stays at that border
  is at best the cut-off hand and often another blue object that took its blob's place
  (a walker crossing where the hand went out keeps the hand's object identity); no
  onset comes from it until it is wholly in view again (a hand raised back in is the
  re-entry path, which reports only a track wholly in view anyway).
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


def born_moving(rested: bool | None, saw_rest: bool) -> bool:
    """Whether the track's object (its ``rested`` flag; None: not judged this frame)
    has never stood still since it appeared, and none of the track's objects had since
    it was acquired (``saw_rest``)."""
    return rested is False and not saw_rest


# per inward direction of a touched border (detector._inward): the (x, y) unit vector
# pointing out through it
_OUT: dict[str, tuple[float, float]] = {
    "up": (0.0, 1.0),  # the bottom border
    "down": (0.0, -1.0),  # the top one
    "left": (1.0, 0.0),  # the right one
    "right": (-1.0, 0.0),  # the left one
}


def running_out(vx: float, vy: float, onset: float, border_dirs: set[Gesture], fast: float) -> bool:
    """Whether the centre's velocity (px/frame) carries it out through a border the blob
    touches at ``fast`` times the onset speed (``onset`` px/frame) or more: a stroke
    that reaches the border still at such a speed does not end in view."""
    for d in border_dirs:
        ox, oy = _OUT[d]
        if vx * ox + vy * oy >= fast * onset:
            return True
    return False


def still_out(was_out: bool, out_now: bool, border_dirs: set[Gesture]) -> bool:
    """The "left the view" state after this frame: set when the track ran into a border
    the blob touches (``out_now``), kept while it touches any border, cleared once it
    is wholly in view."""
    if not border_dirs:
        return False
    return was_out or out_now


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
