"""The resting glove's blob re-born as a new object just before its stroke (``reborn_rest``).

An object (:mod:`.objects`) keeps its identity only between blobs of similar area. A
glove resting partly over the spot where the background learned it, or fragmenting in a
dim or flickering scene, is a blob of half its area, then pieces, then the whole again
as it moves off: a new object each time, with no rest in its history. Its stroke then
"moves steadily since it appeared", and after ``restless`` frames (6) of the stroke the
object is suspect and the onset is blocked, one or two frames before it would have come
(tuning census, session 13: m2100 clip 10 frames 78-88, the track on the glove at rest
from frame 64 to 77, the blob re-born at 79 and 83, the onset blocked as suspect at 88).

The track saw the rest the object lacks: it stood on the glove's blob, which stood
still, until a moment before the new object appeared there. So a track's object that is
suspect only as restless (not in through the border, not off a moving object, no
passer) is not suspect for the track when that object appeared within ``within``
frames of the track's last sight of its object at rest. A walker or car piece is in
through the border or off the mover (suspect either way); a piece born in view on the
move with no rest seen by the track is still judged restless.

Measured (--jobs 1, against main c12b4bd): twelve mixed tuning sets 632 -> 635 of 1361
strokes, wrong commands 6 -> 5; every other shared tuning set (27) identical in strokes
and wrong commands. The strokes gained: m2100 clip 10 frame 85 (the case above) and 261
(the track on the glove since), mix1200 clip 12 frame 187 (onset blocked as suspect,
one raw frame left). The other "block:ms:suspect" misses of the census (18 on mix1200,
mix1201, m2100) seen were a glove raised back into view (in through the border: the
re-entry rules' case), which it leaves suspect.
"""

from __future__ import annotations


def rest_vouches(restless_only: bool, born: int, rest_at: int | None, within: int) -> bool:
    """Whether the track's last sight of its object at rest (frame ``rest_at``; None:
    never) vouches for an object suspect only as restless (``restless_only``), which
    appeared at frame ``born``: at most ``within`` frames after that rest (0: off)."""
    if within <= 0 or not restless_only or rest_at is None:
        return False
    return 0 <= born - rest_at <= within
