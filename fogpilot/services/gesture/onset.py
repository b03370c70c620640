"""Which motions may start a stroke: a hand's stroke starts from rest, a walker's does not.

A blue object walking, driving or swinging past moves at a steady speed from the first
frame it is seen to the last; a hand's stroke accelerates from rest (or out of another
stroke) and stops again within about a second. So a direction may begin only when the
track's speed along it was, at some point in the recent measurements, well below its
speed now (:func:`accelerated`), and a direction that lasts longer than any stroke
(``stroke_max`` frames) is a passing object, not the hand (the detector then treats the
track as "not the hand" for good).

Only measured centres count: positions after a coasted or held (merged) frame start a
new series, and so does the first measurement after an acquisition (a hand-sized window
settling on a bigger blob jumps from the blob's centroid by an arbitrary step: that
centroid is never one of the centres).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from fogpilot.schemas.messages import Gesture

_UNIT: dict[str, tuple[float, float]] = {
    "up": (0.0, -1.0),
    "down": (0.0, 1.0),
    "left": (-1.0, 0.0),
    "right": (1.0, 0.0),
}


@dataclass(frozen=True)
class OnsetConfig:
    """Counts are frames."""

    window: int = 10  # measured centres looked back over for the rest before an onset
    rest_frac: float = 0.5  # the speed must have been below this fraction of the onset's
    stroke_max: int = 30  # frames of one direction in a row beyond which it is no stroke


def along(positions: Sequence[tuple[float, float]], direction: Gesture) -> list[float]:
    """Speeds (px/frame) along ``direction`` over two-frame baselines of ``positions``."""
    ux, uy = _UNIT[direction]
    return [
        ((x1 - x0) * ux + (y1 - y0) * uy) / 2.0
        for (x0, y0), (x1, y1) in zip(positions, positions[2:], strict=False)
    ]


def accelerated(
    positions: Sequence[tuple[float, float]], direction: Gesture, rest_frac: float
) -> bool:
    """True when the motion along ``direction`` rose out of (near) rest within
    ``positions`` (consecutive measured centres, oldest first): some earlier speed along
    it was below ``rest_frac`` times the latest one. Too short a series is no evidence."""
    if direction not in _UNIT:
        return False
    speeds = along(positions, direction)
    if len(speeds) < 2:
        return False
    now = speeds[-1]
    return now > 0 and min(speeds[:-1]) < rest_frac * now


class Centres:
    """The recent consecutive measured centres of one track (see the module doc)."""

    def __init__(self, cfg: OnsetConfig) -> None:
        self.cfg = cfg
        self.points: deque[tuple[float, float]] = deque(maxlen=cfg.window + 2)
        self.skip = False  # the next measurement is no centre of the object either

    def measured(self, x: float, y: float) -> None:
        if self.skip:
            self.skip = False
            return
        self.points.append((x, y))

    def gap(self, this_frame: bool = False) -> None:
        """A frame without a trustworthy measurement: the series starts again
        (``this_frame``: the measurement about to be made this frame is untrustworthy)."""
        self.points.clear()
        self.skip = this_frame

    def allows(self, direction: Gesture) -> bool:
        return accelerated(list(self.points), direction, self.cfg.rest_frac)
