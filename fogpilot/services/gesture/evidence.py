"""Evidence that a followed blob is the hand: it made a stroke (rest, travel, rest).

The one track can sit on the wrong object for seconds: a still flag or shirt acquired
while the hand rested, a car's fragment, a walker, with the glove a blob of its own
beside it (the session-8/9 census of ``mixed`` misses: about half of them). The challenge
rules (:meth:`RobustDetector._challenged`) judge the glove by its size against a hand size
that is either unknown or taught by the wrong object, and by its "suspect" flag (a glove
raised back into view is as suspect as a walker), so a track on a big object ignores a
hand-sized challenger and a suspect track ignores a suspect glove.

What tells a hand from everything else in view is how it moves: it rests, strokes a
hand length or more in under a second, and rests again. A still object never travels; a
walker, a car or a bag moves steadily and never rests in view; a fragment of a passing
object lives for a frame or two. So every followed object (:mod:`.objects`) keeps a
count of the strokes it made: runs that start from rest (``rest`` frames below the
objects' moving speed), carry its centre at least ``travel`` of its own sizes, and end
at rest again within ``max_run`` frames. An object's first centre counts as a rest: a
glove raised back into view, or stroking out of a still blue object it rested on (a new
object as it splits off), counts that arrival once it comes to rest, travelled that far
(the census's commonest case: the track left on the book the glove rested on).

The detector (``evidence`` in :class:`RobustConfig`) lets a track whose own object has
made no stroke give way at once to an object that made one within ``recent`` frames:
the next stroke of the real hand is then tracked from its start. A proven hand's
remembered size still bounds who may take the track (it is the identity), and a rest
before the background was known (``bg_static``: any blue pixel was foreground) counts
for nothing. (Reporting the stroke that gave the evidence at the switch,
``evidence_replay``, made wrong commands: docs/gesture-experiments.md.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)


@dataclass(frozen=True)
class EvidenceConfig:
    """Sizes in the object's own sizes (square root of its area), counts in frames."""

    travel: float = 1.2  # a stroke carries the centre this far, at least
    settle: int = 5  # frames still in a row that count as a rest (before and after)
    max_run: int = 35  # frames from leaving rest to resting again (a stroke + settle)
    # both edges of its box across the travel moved with the centre by this fraction of
    # its shift (a blob that changes shape, a flag whose stripe fades, moves its centre
    # with one edge only) ...
    edges: float = 0.5
    area_ratio: float = 1.6  # ... and its area at the two rests within this factor
    recent: int = 60  # frames a stroke counts as evidence for a switch


class Evidence:
    """Per followed object: where it last rested and the strokes it made since."""

    __slots__ = (
        "home",
        "box",
        "area",
        "border",
        "since",
        "run",
        "strokes",
        "last",
        "start",
    )

    def __init__(self) -> None:
        self.home: tuple[float, float] | None = None  # centre at its last rest (px)
        self.box: Box = (0, 0, 0, 0)  # its box then
        self.area = 0.0  # its area then (px^2)
        self.border = False  # the "rest" is its first sight at the image border
        self.run = 0  # frames since it left that rest
        self.strokes = 0  # rest-travel-rest runs made
        self.last = -(10**9)  # frame of the last one
        self.since = 0  # frame it came to that rest (or was first seen)
        self.start = 0  # ... that of the last stroke's start

    def step(
        self,
        x: float,
        y: float,
        area: float,
        box: Box,
        still: int,
        frame: int,
        cfg: EvidenceConfig,
    ) -> None:
        """One frame of the object: centre (px), area (px^2), box and the frames in a
        row it has been still (``settle`` of them count as a rest)."""
        if still < cfg.settle:
            if self.home is not None:
                self.run += 1
            return
        if self.run > 0 and self.home is not None and self.run <= cfg.max_run:
            if self._stroked(x, y, area, box, cfg):
                self.strokes += 1
                self.last, self.start = frame, self.since
        if self.run > 0 or self.home is None:
            self.since = frame
        self.run = 0
        self.home, self.box, self.area, self.border = (x, y), box, area, False

    def _stroked(self, x: float, y: float, area: float, box: Box, cfg: EvidenceConfig) -> bool:
        """Whether the run from ``home`` to here was a stroke: far enough, the whole
        box carried along and the area kept (not for an arrival through the border: its
        first sight was the fingertips)."""
        assert self.home is not None
        dx, dy = x - self.home[0], y - self.home[1]
        if math.hypot(dx, dy) < cfg.travel * math.sqrt(max(area, 1.0)):
            return False
        if self.border:
            return True
        if not 1.0 / cfg.area_ratio <= area / max(self.area, 1.0) <= cfg.area_ratio:
            return False
        horizontal = abs(dx) >= abs(dy)
        d = dx if horizontal else dy
        lo, hi = (0, 2) if horizontal else (1, 3)
        sign = 1.0 if d > 0 else -1.0
        need = cfg.edges * abs(d)
        return sign * (box[lo] - self.box[lo]) >= need and sign * (box[hi] - self.box[hi]) >= need

    def arrived(self, x: float, y: float, area: float, box: Box, border: bool, frame: int) -> None:
        """A new object: its first centre is its "rest" (the border it came in through,
        the object it split off), so the run into view counts once it rests."""
        if self.home is None:
            self.home, self.box, self.area, self.border = (x, y), box, area, border
            self.since = frame

    def recent(self, frame: int, cfg: EvidenceConfig) -> bool:
        """Whether it made a stroke within ``recent`` frames of ``frame``."""
        return self.strokes > 0 and frame - self.last <= cfg.recent
