"""The stroke that proves the first hand starts from rest (``prove_from_rest``).

With no hand ever proven and no settled size seen when the track was acquired, nothing
tells the glove from any other blue thing: no size (``size_seen`` passes any track), no
image, and the first stroke a track makes is what proves it a hand and teaches the size
every later rule leans on. A hand starts its strokes from rest; a piece of a passing car
(the speckled rear of a car the background half learned) is acquired on the move and
"strokes" along with the car a few frames later, in runs of motion that turn as its
speckle changes shape but never stop. So then an onset needs the track to have seen its
blob stand still since it was acquired (:mod:`.objects` ``rest_frames`` frames below its
moving speed), or its object to have moved for at most ``prove_rest_within`` frames
since it last stood still or appeared (a glove at rest is acquired only once it moves:
the motion cue finds it, its blob may jump as it starts, and a glove that rested
untracked at the start is background where it rested, so its blob appears as it moves
off: the rest, or the blob's birth, lies a few frames before the onset).

The same holds while the proven hand is out of view (``out_born``): its track was lost
at the border and nothing was proven since. The hand comes back through the border;
what is born inside the view meanwhile, on the move, is a piece of something else (a
dim scene's walker whose trousers came into the mask as a cloud of specks that joined
into one hand-sized blob, walking on: fresh tuning seed 5021 clip 26, a wrong "left" 28
frames after the proven hand went out through the bottom border).

Two things tell the hand's own blob from such a piece (session 13): an object that was in
view before the hand went out is no piece born meanwhile (``out_born_since``), and the hand
comes back through the border it went out by, so a stroke into the view from that border
(``out_born_inward``: "up" after it went out through the bottom) is the hand raised back
in, its blob broken into a new object inside the view as it came (tuning seed 5020 clips
12 and 26: "up" strokes of a blob born 3 frames before its onset, the hand out through the
bottom; the born pieces' wrong strokes were "left": 5021 clip 26, mix3731 clip 2).
"Out of view" itself needs care: a proven track lost while its blob touched a border
is out only when it was moving out through that border (``out_moving``; m2103 clip 9,
a fast "down" stroke along the left border broke the track, the glove never left, and
two strokes were held back), and the hand is back once a blob of its size rises in
through the border it went out by (``out_back``; its track is not proven again at once:
mix1200 clip 0, a "left" 35 frames after the hand came back up, was held back; the
walker whose legs the bottom border cut, 5021 clip 26, walks along it and is no return).
Each of these was found on a traced clip; they were measured together, with
``onset_body`` (:mod:`.moving_body`), see ``RobustConfig.onset_body``.

Measured: tuning seed 2100 clip 4, four wrong "left" of a car piece acquired moving 5
frames after the glove left the view, no hand ever proven, its object last still 16
frames before the onset; the first strokes of clips whose glove rested (seeds 2100 clip
13, 2101 clip 0) last stood still 4 and 11 frames before theirs, and those of clips whose
resting glove had become background (4000 clips 9 and 14, 4001 clips 1 and 15; counting
a rest but not the blob's appearing cost 19 strokes on 29 sets) appeared 4 to 6 frames
before theirs.
"""

from __future__ import annotations

from collections.abc import Set
from typing import NamedTuple


class Known(NamedTuple):
    """What is known of the hand: a proven hand's size remembered now, one ever, and a
    settled track's size seen when this track was acquired."""

    hand: bool
    ever: bool
    seen: bool


def saw_still(before: bool, still_frames: int, rest_frames: int) -> bool:
    """Whether the track has seen its blob stand still since acquired: ``before`` (it
    had already) or its object has been below the moving speed for ``rest_frames``
    frames in a row now (``still_frames``)."""
    return before or still_frames >= rest_frames


def rested(seen_still: bool, since_rest: int | None, within: int) -> bool:
    """Whether the track has seen its blob at rest (``seen_still``) or its object stood
    still ``since_rest`` <= ``within`` frames ago (None: not judged this frame)."""
    return seen_still or (since_rest is not None and since_rest <= within)


def may_prove(known: Known, from_rest: bool) -> bool:
    """Whether an onset may come: always when anything of the hand is known (its size
    judges the track), otherwise only from rest (:func:`rested`)."""
    return known.hand or known.ever or known.seen or from_rest


def may_start_out(hand_out: bool, via_border: bool, from_rest: bool) -> bool:
    """``out_born``: while the proven hand is out of view (its track was lost at the
    border and no track was proven since), an onset needs the track's object to have come
    in through the border (the hand coming back; the detector passes an object in view
    since before the hand left here too) or to start from rest (:func:`rested`; the
    detector passes a stroke into the view from the hand's exit border here too): a blob
    born inside the view on the move is not the hand that left."""
    return not hand_out or via_border or from_rest


_OUTWARD: dict[str, tuple[float, float]] = {
    "up": (0.0, 1.0),  # inward "up": the bottom border; out of view is +y
    "down": (0.0, -1.0),
    "left": (1.0, 0.0),  # the right border; out is +x
    "right": (-1.0, 0.0),
}


def went_out(inward: Set[str], vx: float, vy: float, speed: float) -> bool:
    """``out_moving``: whether a proven track lost at a border (``inward``: the directions
    into the view from the borders its blob touched) was moving out through one of them
    at ``speed`` px/frame or more (its velocity ``vx``, ``vy``). A hand that goes out of
    view moves out through the border; a glove lost beside it while it stroked along it
    or rested there (its arm's blob touching the border) is still in view."""
    return any(_OUTWARD[d][0] * vx + _OUTWARD[d][1] * vy >= speed for d in inward if d in _OUTWARD)


def came_back(
    inward: Set[str],
    entered: Set[str],
    velocity: tuple[float, float],
    area: float,
    hand: float | None,
    band: tuple[float, float],
) -> bool:
    """``out_back``: whether an object that came in through the border the hand went out
    by (``entered``: the inward directions of its entry box; ``inward``: those of the
    hand's exit) since it left, moving into the view (``velocity`` px/frame: its inward
    speed at least half a pixel a frame and more than its speed along the border; a
    walker whose legs the bottom border cuts walks along it), ``area`` px^2 within
    ``band`` of the hand's (``hand``), is the hand back in view: no longer out, though
    not proven again yet."""
    if hand is None or not band[0] * hand <= area <= band[1] * hand:
        return False
    vx, vy = velocity
    for d in inward & entered:
        if d not in _OUTWARD:
            continue
        ox, oy = _OUTWARD[d]
        into = -(ox * vx + oy * vy)
        along = abs(oy * vx - ox * vy)
        if into >= 0.5 and into > along:
            return True
    return False
