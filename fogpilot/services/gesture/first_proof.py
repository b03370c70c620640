"""The stroke that first proves a hand starts from rest (``prove_from_rest``).

With no proven hand remembered there is no size or image to tell the glove from any
other blue thing, and the first stroke a track makes is what proves it a hand (and
teaches the hand's size, the identity every later rule leans on). A hand rests between
its strokes, and a glove in view is still for a moment before its first one; a piece of
a passing car (the speckled rear of a car the background half learned) is acquired on
the move and "strokes" along with the car three frames later. Its object may have stood
still long before (a speck of the car that flickered in place), so the object's own
history does not tell: only what the track saw since it was acquired does. So, while no
proven hand is remembered, an onset needs the track to have seen its blob stand still
(:mod:`.objects` ``rest_frames`` frames below its moving speed) since it was acquired.
Tuning seed 2100 clip 4: four wrong "left" of a car piece acquired moving, 5 frames
after the glove left the view, no hand ever proven.
"""

from __future__ import annotations


def saw_still(before: bool, still_frames: int, rest_frames: int) -> bool:
    """Whether the track has seen its blob stand still since acquired: ``before`` (it
    had already) or its object has been below the moving speed for ``rest_frames``
    frames in a row now (``still_frames``)."""
    return before or still_frames >= rest_frames


def may_prove(hand_known: bool, seen_still: bool) -> bool:
    """Whether an onset may come: always with a proven hand remembered (its size and
    image judge the track), otherwise only from a track that has seen its blob at rest."""
    return hand_known or seen_still
