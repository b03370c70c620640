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
* **Left the view** (``onset_after_leave``): a track whose last stroke carried it into
  a border it then touched followed a hand leaving the view. What stays at that border
  is at best the cut-off hand and often another blue object that took its blob's place
  (a walker crossing where the hand went out keeps the hand's object identity); no
  onset comes from it until it is wholly in view again (a hand raised back in is the
  re-entry path, which reports only a track wholly in view anyway).
* **Crept** (``onset_crept``): a track that drifted steadily for ``onset_drift`` frames
  (:mod:`.drift`) gets no onset until it has stood still: a hand starts its strokes
  from rest. The drift run itself starts again at a turn, and a car fragment's centre
  wobbling across its travel turned it; the "stroke" came in the next frame.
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

# the direction pointing into the view from the border a stroke in ``d`` runs into
_INWARD_OF: dict[str, Gesture] = {"up": "down", "down": "up", "left": "right", "right": "left"}


def born_moving(rested: bool | None, saw_rest: bool) -> bool:
    """Whether the track's object (its ``rested`` flag; None: not judged this frame)
    has never stood still since it appeared, and none of the track's objects had since
    it was acquired (``saw_rest``)."""
    return rested is False and not saw_rest


def stroked_out(last: Gesture, border_dirs: set[Gesture]) -> bool:
    """Whether the stroke ``last`` points out through a border the blob touches
    (``border_dirs``: inward directions of the touched borders, detector._inward)."""
    inward = _INWARD_OF.get(last)
    return inward is not None and inward in border_dirs


def still_out(was_out: bool, last: Gesture, border_dirs: set[Gesture]) -> bool:
    """The "left the view" state after this frame: set when the last stroke ran into a
    border the blob touches, kept while it touches any border, cleared once it is
    wholly in view."""
    if not border_dirs:
        return False
    return was_out or stroked_out(last, border_dirs)


def still_crept(was: bool, drift: Drift, frames: int) -> bool:
    """The "crept" state after this frame: set once ``drift`` has run ``frames`` frames
    (0: never), kept until it has stood still (``rest`` frames below its speed)."""
    if drift.drifting(frames):
        return True
    return was and drift.still < drift.cfg.rest


def one_fit(looks: Iterable[bool]) -> bool:
    """Whether the baseline's centres (per frame: found by the template) are all of one
    kind of measurement."""
    kinds = set(looks)
    return len(kinds) <= 1


def same_borders(borders: Iterable[frozenset[Gesture]]) -> bool:
    """Whether the blob touched the same borders in each frame of the baseline."""
    return len(set(borders)) <= 1
