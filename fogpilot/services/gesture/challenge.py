"""Who may take the one track from a still glove: one object, and only another one.

The challenge rule (:meth:`RobustDetector._challenged`) lets a still track (a blue book
acquired while the hand rested) give way to a moving, hand-sized blob elsewhere after
``3`` frames in a row. Two ways it took the track from a glove resting between strokes
beside a passing object (moving-distractor tuning seeds 1240-1243, 151000):

* the frames were counted whoever the challenger was: a car whose colour was taken out
  of the mask (:mod:`.mover_colour`) leaves pieces (its rim, its front edge) that are a
  new object every frame, each moving and hand-sized for that frame; three in a row
  took the track, the new track on a car piece taught the glove's template the car's
  colour, and the glove, merged with the car a moment later, was no longer found by it
  (seed 1243 clip 3: 2 strokes). ``challenge_same``: the frames count only while one
  followed object (:mod:`.objects`) challenges;
* a bag entering at the border challenged the resting glove; the track was dropped, and
  the acquisition that followed chose the glove's own blob again, as a fresh track: it
  lost what the old one knew (proven: its onset after the bag passed across it was then
  held back as a blind track's, seed 1240 clip 6). ``challenge_keep``: when the
  acquisition picks the blob the challenged track was measured on, that track goes on.

Both only for a glove at rest (``RobustDetector._resting_hand``: a track that made a
stroke, of the remembered hand's size, not on a suspect object). For every track they
lost 6 strokes of 97 on the mixed clips of seed 1201 and made a wrong command there (not
diagnosed clip by clip; the likely reading: a track left on another object after the
glove left was kept from the glove raised back into view, a new object every frame or
two as its fingertips join).
"""

from __future__ import annotations

from collections.abc import Set
from typing import TypeVar

T = TypeVar("T")


def challenged_for(
    count: int, last: T | None, now: T | None, challenged: bool, same: bool
) -> tuple[int, T | None]:
    """Frames in a row a track has been challenged, and by whom, after this frame.

    ``last``: the challenger of the frames counted so far; ``now``: this frame's best
    challenger (its followed object, None when it has none); ``challenged``: whether
    any blob challenged it this frame. With ``same`` the count starts again at 1 when
    the challenger is another object than before (or one that is not followed)."""
    if not challenged:
        return 0, None
    if same and count > 0 and (now is None or now is not last):
        return 1, now
    return count + 1, now


def keeps_track(ids: Set[int], best: int, merged: bool, measured: bool) -> bool:
    """Whether the blob ``best`` chosen by the acquisition after a challenge is the one
    the challenged track was measured on this frame (``ids``: its components; not a
    merged mass nor a frame without a measurement): the track then goes on as it was."""
    return measured and not merged and best in ids
