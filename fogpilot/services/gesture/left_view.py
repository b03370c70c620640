"""Two onset guards against a track left on something that is not the hand.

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
"""

from __future__ import annotations

from fogpilot.schemas.messages import Gesture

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
