"""Every blob of the glove mask followed from frame to frame: who is passing by.

The glove detector follows one track, the hand. Other blue things in view are followed
here too, cheaply (nearest-prediction association of the connected components, a
constant-velocity filter each), so that the detector knows, for any blob, how long it
has been in view, whether it entered through the image border and whether it has ever
stood still. A hand rests between its strokes and a stroke lasts under a second; a
person, a car or a bag passing by moves steadily for seconds, usually in from the edge
of the view. So:

* a **passer** has moved steadily for longer than ``stroke_max`` frames: it is never the
  hand (not acquired, and a track that turns out to sit on one alone is dropped);
* an object that came in through the border, or appeared on a moving object that did
  not carry on as before (a walker that broke up, merged with something or was slowed
  by a merge: not a hand left behind by a walker that walks on), or has
  moved steadily for ``restless`` frames since it appeared, and has not stood still
  since is **suspect**: a track on it starts no stroke (a hand rests
  between its strokes, a walker does not stop) and gives way to any other moving blob.

Identity is kept only between blobs of similar area: a blob that merged with another one
(a walker passing over the glove) or split off one is a new object.
"Moving" means a steady speed in a steady direction (a trembling hand's velocity turns
round every few frames). Sizes and speeds are
in analysis px, frames; an object's size is the square root of its area.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fogpilot.services.gesture.evidence import Evidence, EvidenceConfig
from fogpilot.services.gesture.fast_match import far_pairs


@dataclass(frozen=True)
class ObjectsConfig:
    gate: float = 1.0  # association radius around the prediction, object sizes (+ speed)
    area_ratio: float = 2.0  # a blob this many times larger or smaller is another object
    move_speed: float = 0.01  # speed (sizes/frame) above which an object is moving ...
    move_px: float = 0.5  # ... and at least this many px/frame
    turn: float = 0.5  # cosine to the run's direction below which a motion is a new one
    spawn_margin: float = 0.25  # object sizes around a moving object's box that count as on it
    stroke_max: int = 30  # frames of steady motion beyond which it is a passer-by
    rest_frames: int = 3  # frames below ``move_speed`` in a row that count as standing still
    leaving: bool = True  # a piece beside a mover that carries on steadily is not its piece
    restless: int = 6  # frames of steady motion, never still since it appeared: suspect
    max_missed: int = 2  # frames an unmatched object is kept (predicted) before dropped
    alpha: float = 0.7  # position gain of the per-object filter
    beta: float = 0.3  # velocity gain
    # second pass for the leftovers (:mod:`.fast_match`): object sizes (plus twice the
    # speed) a blob may have moved from an object seen last frame (0: no second pass)
    fast_reach: float = 0.0
    # ... and a blob on a moving object's moved box may be this many times smaller than
    # it there (a fast glove's smear: its mask shrinks)
    fast_shrink: float = 5.0
    # ... and only for an object with a history: it stood still since it appeared (a
    # glove that rested, then stroked) or came in through the border (a hand raised back
    # in); one born in view already moving (a fading ghost, a piece of a cloud) may not
    fast_known: bool = False
    evidence: EvidenceConfig = field(default_factory=EvidenceConfig)  # strokes made (.evidence)


@dataclass(frozen=True)
class BlobView:
    """What the registry needs of one blob: label, centroid (px), area (px^2), border."""

    label: int
    x: float
    y: float
    area: float
    at_border: bool
    box: tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)
    # its centre lies where a passing object's colour was taken out of the mask this
    # frame (:mod:`.mover_colour`): new there, it is a piece of that object
    carved: bool = False
    # the tracked glove coming out of a merge (:mod:`.emerged`): no piece of the passer
    glove: bool = False


class Thing:
    """One followed blob."""

    def __init__(self, b: BlobView, spawned: bool = False, frame: int = 0) -> None:
        self.x, self.y, self.area = b.x, b.y, b.area
        self.size = max(b.area, 1.0) ** 0.5  # px
        self.box = b.box
        self.vx = self.vy = 0.0
        self.ux = self.uy = 0.0  # direction of the current run of motion
        self.age = 0
        self.missed = 0
        self.moving = 0  # frames in a row above ``move_speed``
        self.still = 0  # frames in a row below it
        self.rested = False  # has stood still since it appeared
        self.last_rest = -(10**9)  # the last update at which it had stood still (.first_proof)
        self.entered = b.at_border or spawned  # appeared at the border or on a moving object
        self.via_border = b.at_border and not spawned  # appeared at the border (not off a mover)
        self.entry_box = b.box if self.via_border else None  # its box as it appeared there
        self.passer = False  # moved steadily longer than a stroke: not the hand
        self.restless = False  # moving steadily since it appeared, for a while
        self.ev = Evidence()  # the strokes it made (:mod:`.evidence`)
        self.ev.arrived(b.x, b.y, b.area, b.box, b.at_border, frame)

    @property
    def suspect(self) -> bool:
        """Came in through the border or off a moving object, or has moved steadily
        since it appeared, and never stood still since (or a passer)."""
        return self.passer or (not self.rested and (self.entered or self.restless))


class Objects:
    """``update(blobs)`` per frame; returns each blob's :class:`Thing` by label."""

    def __init__(self, cfg: ObjectsConfig | None = None) -> None:
        self.cfg = cfg or ObjectsConfig()
        self.things: list[Thing] = []
        self.frame = 0  # updates so far (the evidence's clock)

    def _matches(self, blobs: list[BlobView]) -> dict[int, Thing]:
        cfg = self.cfg
        pairs: list[tuple[float, int, int]] = []
        for i, th in enumerate(self.things):
            px, py = th.x + th.vx, th.y + th.vy
            reach = cfg.gate * th.size + abs(th.vx) + abs(th.vy)
            for j, b in enumerate(blobs):
                if not 1.0 / cfg.area_ratio <= b.area / max(th.area, 1.0) <= cfg.area_ratio:
                    continue
                d = abs(b.x - px) + abs(b.y - py)
                if d <= reach:
                    pairs.append((d / th.size, i, j))
        pairs.sort()
        taken_t: set[int] = set()
        out: dict[int, Thing] = {}
        for _, i, j in pairs:
            if i in taken_t or blobs[j].label in out:
                continue
            taken_t.add(i)
            out[blobs[j].label] = self.things[i]
        return out

    def _step(self, th: Thing, b: BlobView) -> None:
        cfg = self.cfg
        px, py = th.x + th.vx, th.y + th.vy
        rx, ry = b.x - px, b.y - py
        th.x, th.y = px + cfg.alpha * rx, py + cfg.alpha * ry
        th.vx += cfg.beta * rx
        th.vy += cfg.beta * ry
        th.area = 0.7 * th.area + 0.3 * b.area
        th.size = max(th.area, 1.0) ** 0.5
        th.box = b.box
        th.age += 1
        th.missed = 0
        speed = (th.vx**2 + th.vy**2) ** 0.5
        if speed >= max(cfg.move_speed * th.size, cfg.move_px):
            ux, uy = th.vx / speed, th.vy / speed
            if th.moving and ux * th.ux + uy * th.uy >= cfg.turn:
                th.moving += 1
            else:  # a new run of motion (from rest, or turned round)
                th.moving, th.ux, th.uy = 1, ux, uy
            th.still = 0
        else:
            th.moving, th.still = 0, th.still + 1
        th.rested = th.rested or th.still >= cfg.rest_frames
        if th.still >= cfg.rest_frames:
            th.last_rest = self.frame
        th.passer = th.passer or th.moving > cfg.stroke_max
        th.restless = th.restless or th.moving >= cfg.restless
        th.ev.step(th.x, th.y, b.area, b.box, th.still, self.frame, cfg.evidence)

    def _on_mover(self, b: BlobView, matched: set[int] | None = None) -> bool:
        """Whether ``b``'s centre lies on (the predicted box of) an object in motion, or
        a suspect one, that is not much smaller than ``b`` (a fragment of it, a piece
        split off it, or it merged with something; not a fragment of the glove filling
        out to the whole). A walker that merged with the resting glove moves slowly while
        merged; the pieces it splits into are as suspect as it was."""
        for th in self.things:
            if not (th.moving >= 2 or th.suspect) or th.area < 0.5 * b.area:
                continue
            if matched is not None and id(th) in matched and th.moving >= 2:
                continue  # it carries on as before: this piece is something leaving it
            if self._lies_on(b, th):
                return True
        return False

    def _lies_on(self, b: BlobView, th: Thing) -> bool:
        """Whether ``b``'s centre lies on ``th``'s box moved by its speed (with a margin)."""
        m = self.cfg.spawn_margin * th.size
        x0, y0, x1, y1 = th.box
        inside = x0 + th.vx - m <= b.x <= x1 + th.vx + m and y0 + th.vy - m <= b.y <= y1 + th.vy + m
        return bool(inside)

    def _match_far(
        self, blobs: list[BlobView], matched: dict[int, Thing], spawned: dict[int, bool]
    ) -> None:
        """Pair the leftovers within a wider reach (:mod:`.fast_match`): a blob that moved
        too fast for the first pass keeps its object. A blob born on a mover (its piece,
        suspect) is paired only with the moving object it lies on: that mover itself
        moved on (a fast glove's blob lies on the box of the glove a frame ago), and may
        be smaller than the area ratio allows (its smear shrinks the mask)."""
        taken = {id(th) for th in matched.values()}
        things = [th for th in self.things if id(th) not in taken]
        free = [b for b in blobs if b.label not in matched]
        if not things or not free:
            return

        ratio = self.cfg.area_ratio

        def admit(th: Thing, b: BlobView) -> bool:
            if self.cfg.fast_known and (th.passer or not (th.rested or th.via_border)):
                return False
            k = b.area / max(th.area, 1.0)
            if k > ratio:
                return False
            on = (th.moving >= 2 or th.suspect) and self._lies_on(b, th)  # (_on_mover's)
            if on and k >= 1.0 / self.cfg.fast_shrink:
                return True  # the mover itself, moved on (smeared: smaller)
            return k >= 1.0 / ratio and not spawned[b.label]

        for i, j in far_pairs(things, free, self.cfg.fast_reach, admit):
            matched[free[j].label] = things[i]
            del spawned[free[j].label]

    def update(self, blobs: list[BlobView]) -> dict[int, Thing]:
        matched = self._matches(blobs)
        # judged on last frame's objects, before any of them moves on to a new blob
        going = {id(th) for th in matched.values()} if self.cfg.leaving else None
        spawned = {
            b.label: not b.glove and (b.carved or self._on_mover(b, going))
            for b in blobs
            if b.label not in matched
        }
        if self.cfg.fast_reach > 0:
            self._match_far(blobs, matched, spawned)
        seen = {id(th) for th in matched.values()}
        for b in blobs:
            th = matched.get(b.label)
            if th is None:
                matched[b.label] = th = Thing(b, spawned[b.label], self.frame)
                self.things.append(th)
                seen.add(id(th))
            else:
                self._step(th, b)
        kept = []
        for th in self.things:
            if id(th) not in seen:
                th.missed += 1
                th.x, th.y = th.x + th.vx, th.y + th.vy
            if th.missed <= self.cfg.max_missed:
                kept.append(th)
        self.things = kept
        self.frame += 1
        return matched
