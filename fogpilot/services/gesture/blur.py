"""A stroke under way, measured through the motion blur of its fastest frames.

A fast stroke (0.25-0.35 s, ``fast``) carries the glove about a hand size per frame; the
camera's exposure smears it along the stroke, its saturated core shrinks and the colour
mask keeps a fraction of the hand (measured: tuning seed 173000 clip 24, 880 px^2 at
rest, 565, 397, then 186 and 116 px^2 at the stroke's peak). Below ``min_fill`` of the
track's area the window counted as empty, the track coasted (no direction across a
gap) and the stroke was lost after its first frame or two, before the debouncer's
three.

The smear is the glove itself, ahead of where it was, in the stroke's direction; so
while a stroke is under way (its onset passed every check) a window holding at least
``frac`` of the track's area whose centre lies ahead of the last measured centre along
the stroke still measures the glove (the track's size is kept: the smear is no new
size), when the track moves fast enough to smear at all (``fast`` hand sizes per frame):
a slow "stroke" whose mask fades is a fragment of noise dying out (shared mixed set seed
1200 clip 9: a speckle cloud's 2-frame "left" at 0.13 hand sizes per frame, which the
plain rule dropped as the cloud faded, was carried to a third frame and confirmed). At
rest or against the stroke the rule is the plain one.
"""

from __future__ import annotations

from fogpilot.schemas.messages import Gesture

_AXES: dict[str, tuple[float, float]] = {
    "left": (-1.0, 0.0),
    "right": (1.0, 0.0),
    "up": (0.0, -1.0),
    "down": (0.0, 1.0),
}


def blurred_stroke(
    direction: Gesture,
    last: tuple[float, float] | None,
    centre: tuple[float, float],
    mass: float,
    area: float,
    frac: float,
    speed: float = 0.0,
    fast: float = 0.0,
) -> bool:
    """Whether a window of ``mass`` px^2 centred at ``centre`` measures a stroke in
    ``direction`` (the track's, ``none`` when none is under way) of a glove of ``area``
    px^2 last measured at ``last``: at least ``frac`` of its area, ahead along the
    stroke, and the track fast enough to smear (``speed``, px/frame, at least ``fast``
    hand sizes, the square root of ``area``, per frame). False with ``frac`` 0, no
    stroke or no last centre."""
    if frac <= 0 or direction == "none" or last is None or mass < frac * area:
        return False
    if speed < fast * area**0.5:
        return False
    ux, uy = _AXES[direction]
    return (centre[0] - last[0]) * ux + (centre[1] - last[1]) * uy > 0.0
