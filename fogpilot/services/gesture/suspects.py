"""A stroke of an object that turns suspect ends there.

No stroke starts on a suspect object (:mod:`.objects`: in through the border or off a
moving one, or moving steadily since it appeared, and never at rest since). An object
turns suspect as its motion goes on (``restless``: six frames of steady motion), so a
track acquired on a piece of a walker can start its "stroke" a frame or two before, and
the stroke then went on while the walker walked: the debouncer confirms three frames
after the onset, and the command was out (tuning seeds 960/962, ``mixed``: 4 of their
10 wrong commands, a track on a walker's fragment acquired mid-view).

Only an object suspect because it came in (through the border or off a moving object)
or passes by: one suspect only for moving steadily since it appeared (``restless``) may
be a glove that was moving when first seen whole; its stroke, ended, never proved the
track a hand, and nothing kept the glove out of the background as it rested next. A
hand's object stood still between its strokes (a rested object is never suspect again,
bar a passer-by), so a hand's stroke is cut only when its blob has just become a new
object off a moving one and kept moving since: by then its command is usually out.
(Ending the stroke also of a track acquired while a hand was remembered on an object
suspect only for moving since it appeared, ``suspect_ends_known``, cost strokes once
``clutter_apart`` was on: docs/gesture-experiments.md.)

The held-back stroke of a hand raised back into view (``reentry``) is reported as
before: it is a suspect object's by construction. But not one whose onset was held back
because the track had been creeping steadily for ``onset_drift`` frames
(``reentry_drift``): a walker in from the border crept, sped up and slowed, and that
slowing was reported as a hand's stroke ending (seed 962 clip 54, a wrong command). Nor
one the track has not gone over its last second (``reentry_along``): the centre of a
glove merged with a walker jumped up in one frame, an "up" was held back and reported
ten frames later as the glove, stroking right, slowed (all-conditions seed 600 clip 26,
a wrong command once an object apart from the glove no longer refused it, :mod:`.apart`).
"""

from __future__ import annotations


def ends_on_suspect(suspect: bool, replaying: bool) -> bool:
    """Whether a direction under way is dropped: its object is suspect and it is not a
    re-entry's held-back stroke being reported."""
    return suspect and not replaying


def moved_along(direction: str, dx: float, dy: float, min_px: float, dominance: float) -> bool:
    """Whether a displacement (px) goes ``direction`` ("up": -y) by ``min_px`` at least,
    ``dominance`` times more than across."""
    along = {"up": -dy, "down": dy, "left": -dx, "right": dx}.get(direction, 0.0)
    across = abs(dx) if direction in ("up", "down") else abs(dy)
    return along >= min_px and along >= dominance * across
