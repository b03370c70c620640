"""A track blind only because the glove rests against a still blue object.

A frame in which the glove is merged with another blue blob and cannot be measured on
its own is "blind" (ambiguous), and after it the track must be seen at rest before it
may start a stroke (:meth:`.drift.Drift.lost_sight`, ``onset_after_blind``): it may have
come out of the merge on a piece of a passing walker or car, which moves on. A still
object (a book, a flag) has no moving piece to come out on: what leaves a merge with it
moving is the glove. With no hand remembered yet (the start of a clip), every merge is
blind (the moving-pixel follow needs the hand's size), so a glove that rested against a
book at the start and stroked off it was held back for the whole stroke: the first
stroke of still-distractor tuning clips (seed 5003 clips 3, 7, 8; 5001 clip 12; 5002
clip 4).

So a blind frame makes the track unsure only when the merged blob's followed object
(:mod:`.objects`, the largest component under the track's window) is not standing still
(``rest_frames`` frames below its moving speed; in its first frames, not moving yet: at
the start of a clip every object is that young) or is suspect (in through the border or
off a mover, never at rest since).
"""

from __future__ import annotations

from fogpilot.services.gesture.objects import Thing


def merged_with_still(thing: Thing | None, rest_frames: int) -> bool:
    """Whether the blob the blind track sits in is an object standing still: at least
    ``rest_frames`` frames in a row below its moving speed (younger than that: not
    moving), and not suspect."""
    if thing is None or thing.suspect:
        return False
    if thing.age < rest_frames:
        return thing.moving == 0
    return thing.still >= rest_frames
