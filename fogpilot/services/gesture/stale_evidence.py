"""Evidence from before the proven hand came back into view does not take it away.

A glove that rested on a blue book (or in front of a learned spot) and then dropped out
of view leaves behind, where it rested, the object that was followed as it: the book's
pixels it covered while the background was learned are glove-coloured and unlearned (a
ghost of the hand's own shape and size), and that followed object keeps the strokes the
glove made (:mod:`.evidence`). When the glove is raised back into view and taken by the
hand-return rule (:mod:`.returning`), the evidence rule (``RobustDetector._stroked_instead``)
hands the track straight back to that left-behind object (its "stroke" is recent, the
returning glove's own object has made none yet), the return rule takes it again, and
the track flips between the two every frame while the glove strokes (tuning seed 4010
clip 13, frames 238-250: two strokes).

``evidence_fresh``: a track acquired as the returning hand gives way only to a stroke
made after its own object appeared: the strokes before it were the hand's, made before
it left the view, and the hand is the one coming back.
"""

from __future__ import annotations


def before_return(last_stroke: int, arrived: int) -> bool:
    """Whether a stroke ending at frame ``last_stroke`` was made before the returned
    track's own object appeared (frame ``arrived``, the objects' clock)."""
    return last_stroke <= arrived
