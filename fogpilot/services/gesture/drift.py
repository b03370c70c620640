"""The track's own drift: steady motion too slow for a stroke, held for a while.

A hand starts its stroke from rest: it accelerates through the onset speed within a
frame or two of leaving its resting spot. A track that slid off the resting hand onto a
fragment of a passing car (after the car merged with the glove and split again) creeps
along with the car, steadily, below the onset speed, for many frames, until the fragment
shrinks or speeds up and its centre crosses the onset speed: a stroke nobody made. The
object registry (:mod:`.objects`) calls such a blob suspect only while it keeps its
identity there, and a fragment of a breaking-up blob is a new object every few frames
(tuning seeds 903/904/602, ``mixed``: each of their 4 wrong commands came from such a
track, never marked suspect in the frame of its onset).

So the track's measured centre is judged by itself: frames in a row it has moved
steadily (one direction, above ``speed`` hand sizes and ``min_px`` px per frame) while
no stroke was under way. ``drifting(n)``: that run is at least ``n`` frames; only a rest
(``rest`` frames below that speed) or a turn starts it again.

A track that comes out of a merge with a moving object (an ambiguous frame,
:meth:`Drift.lost_sight`) may come out on a piece of it and make its onset within a few
frames, before any drift shows: :meth:`Drift.blocked` then also holds back a stroke
until the track was seen at rest (``rest`` frames under ``settle`` onset speeds; a
resting glove's fading mask moves its centre by about a px a frame, more than the drift
speed). The detector applies that only to a track that never made a stroke.
Units: analysis px, frames.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DriftConfig:
    speed: float = 0.01  # hand sizes per frame above which the centre moves ...
    min_px: float = 0.5  # ... and at least this many px per frame
    turn: float = 0.5  # cosine to the run's direction below which it is a new run
    rest: int = 3  # frames below that speed in a row that end a run (standing still)
    # onset speeds above which a frame is a stroke's, not drift (a stroke whose onset
    # another rule holds back for a few frames is no drift; a fragment creeping with a
    # car moves about at the onset speed of its own small size)
    fast: float = 1.5
    settle: float = 0.5  # onset speeds below which a frame counts to a rest after blindness
    # ... or its last ``rest_span`` measured centres within ``rest_spread`` hand sizes
    # of their mean (0: off): a resting glove in a dim, noisy scene jitters by a px or
    # two a frame, above ``settle`` onset speeds in one frame of three, and was never
    # "at rest" three frames in a row (tuning seed 961 clip 40, ``mixed``: every stroke
    # of a track followed blind once held back for 40 frames); its place does not move
    # OFF: on seeds 960-963/903/904 (20 mixed clips) +1 stroke of 162 and +1 wrong
    # command (a track followed by its template inside a merged mass, then out of it
    # on a piece of a walker; also with the rest counted only on a blob of its own)
    rest_spread: float = 0.0
    rest_span: int = 8
    # A run must make headway: the centre's net shift along the run's direction since
    # it began, at least this fraction of what the drift speed (``speed`` hand sizes,
    # ``min_px``) covers in the frames since then (0: off). A resting glove's centre
    # jitters back and forth about that speed; the frames that happen to point the same
    # way joined one run, two still frames between them did not end it, and the run
    # reached ``onset_drift`` with the hand where it began: the next stroke was held back
    # from its first frame to its last (sessions-8 tuning seeds 151000 clip 0, 157000
    # clips 7 and 14: three clean/white-balance strokes). A car fragment creeping along
    # covers its distance.
    progress: float = 1.0


class Drift:
    """``update`` once per frame the track has a measured velocity."""

    def __init__(self, cfg: DriftConfig | None = None) -> None:
        self.cfg = cfg or DriftConfig()
        self.run = 0  # frames of steady motion with no stroke under way
        self.still = 0  # frames in a row below the speed
        self.ux = self.uy = 0.0  # direction of the run
        self.unsure = False  # followed blind (ambiguous) since it last stood still
        self.calm = 0  # frames in a row below ``settle`` onset speeds
        self.dx = self.dy = 0.0  # px the centre moved since the run began (``progress``)
        self.elapsed = 0  # frames since the run began

    def lost_sight(self) -> None:
        """The track had no trustworthy measurement this frame (merged with a moving
        object): what it comes out on may be a piece of that object, so it must be seen
        standing still before its next stroke (:meth:`blocked`)."""
        self.unsure = True

    def update(self, vx: float, vy: float, size: float, stroking: bool, onset: float) -> None:
        """One frame: velocity (px/frame) of the measured centre, the hand's size (px),
        whether a stroke is under way (its frames are the stroke's, not drift) and the
        onset speed (px/frame). A frame ``fast`` times that or faster is not counted."""
        cfg = self.cfg
        speed = (vx * vx + vy * vy) ** 0.5
        # a resting glove's mask (speckled, fading into the background) moves its
        # centre by up to a px a frame: under ``settle`` onset speeds it is at rest
        self.calm = self.calm + 1 if speed < cfg.settle * onset else 0
        if self.calm >= cfg.rest:
            self.unsure = False
        floor = max(cfg.speed * size, cfg.min_px)
        if speed < floor:
            self.still += 1
            if self.still >= cfg.rest:
                self.run = 0
            else:
                self._move(vx, vy)
            return
        self.still = 0
        ux, uy = vx / speed, vy / speed
        if stroking:
            # a stroke is the hand's own motion: the run starts again after it
            self.run, self.ux, self.uy = 0, ux, uy
            return
        if speed >= cfg.fast * onset:
            return
        if self.run and ux * self.ux + uy * self.uy >= cfg.turn:
            self._move(vx, vy)
            if self.headway(floor):
                self.run += 1
                return
        self.run, self.ux, self.uy = 1, ux, uy
        self.dx, self.dy, self.elapsed = vx, vy, 1

    def _move(self, vx: float, vy: float) -> None:
        """Add one frame's shift (px) to the run's (while one is under way)."""
        if self.run:
            self.dx, self.dy, self.elapsed = self.dx + vx, self.dy + vy, self.elapsed + 1

    def headway(self, floor: float) -> bool:
        """Whether the run's net shift along its direction is at least ``progress`` times
        ``floor`` px per frame since it began (True with ``progress`` 0)."""
        need = self.cfg.progress * floor * self.elapsed
        return self.cfg.progress <= 0 or self.dx * self.ux + self.dy * self.uy >= need

    def settle_at(self, centres: list[tuple[float, float]], size: float) -> None:
        """Clear the blind flag when the last ``rest_span`` of these centres (px, oldest
        first) stay within ``rest_spread`` hand sizes (``size`` px) of their mean."""
        cfg = self.cfg
        if not self.unsure or cfg.rest_spread <= 0 or len(centres) < cfg.rest_span:
            return
        pts = centres[-cfg.rest_span :]
        mx = sum(p[0] for p in pts) / len(pts)
        my = sum(p[1] for p in pts) / len(pts)
        spread = max(max(abs(p[0] - mx), abs(p[1] - my)) for p in pts)
        if spread < cfg.rest_spread * size:
            self.unsure = False

    def drifting(self, frames: int) -> bool:
        """Whether it has drifted steadily for ``frames`` frames (0: never)."""
        return 0 < frames <= self.run

    def blocked(self, frames: int, after_blind: bool) -> bool:
        """Whether no stroke may start now: drifting for ``frames`` frames, or (with
        ``after_blind``) not seen still since it was last followed blind."""
        return self.drifting(frames) or (after_blind and self.unsure)
