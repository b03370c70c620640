"""Glove track (alpha-beta, constant velocity) and the direction classifier.

Units: analysis-image px and frames. The direction is decided from the displacement of
the measured centre over ``baseline`` frames, normalised by the hand's size (the square
root of its blob area), so the same thresholds hold for a near and a far hand.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from fogpilot.schemas.messages import Gesture


@dataclass(frozen=True)
class TrackConfig:
    """Tuning of the track and direction logic (tuned on synth seeds 0-99 only)."""

    alpha: float = 0.8  # position gain of the alpha-beta filter
    beta: float = 0.4  # velocity gain
    max_missed: int = 8  # frames the track coasts without a measurement before it drops
    baseline: int = 2  # frames between the two centres compared for direction
    on: float = 0.07  # onset speed, hand sizes (sqrt area) per frame
    off: float = 0.035  # release speed (hysteresis), hand sizes per frame
    dominance: float = 1.4  # the major axis must beat the minor one by this factor
    min_px: float = 0.25  # px/frame floor on the onset speed (analysis px)
    warmup: int = 3  # measurements after (re)acquisition before a direction is trusted
    release_frac: float = 0.35  # a stroke ends when its speed falls below this of its peak
    jitter_k: float = 1.0  # onset speed floor, times the measurement jitter (see Track)
    jitter_rate: float = 0.1  # EMA weight of one frame in the jitter estimate
    rearm: bool = True  # after a release, no new onset until the speed fell below onset


class Track:
    """State of the tracked glove in analysis px."""

    def __init__(self, x: float, y: float, area: float, cfg: TrackConfig) -> None:
        self.cfg = cfg
        self.x, self.y = x, y
        self.vx = self.vy = 0.0
        self.size = float(np.sqrt(max(area, 1.0)))
        self.area = area
        self.missed = 0
        self.age = 0
        self.history: deque[tuple[float, float]] = deque(maxlen=cfg.baseline + 1)
        self.history.append((x, y))
        # bounding boxes (x0, y0, x1, y1) of its blob, aligned with ``history`` when kept
        self.boxes: deque[tuple[int, int, int, int]] = deque(maxlen=cfg.baseline + 1)
        self.direction: Gesture = "none"
        self.peak = 0.0  # fastest speed along the current direction (px/frame)
        self.armed = True  # an onset may start (False from a release until the hand slowed)
        self.recent: deque[tuple[float, float]] = deque(maxlen=30)  # ~1 s of centres
        self._spread = 0.0  # is_still's spread of ``recent`` (px) and the deque's ends then
        self._spread_of: tuple[tuple[float, float], tuple[float, float]] | None = None
        self.challenger = 0  # frames another blob has looked more like the hand
        self.held = 0  # consecutive frames without a trustworthy (unambiguous) measurement
        self.was_ambiguous = False  # it has been ambiguous at least once (the detector's)
        self.ref: float | None = None  # remembered hand area (px^2) when it was acquired
        self.oversize = 0  # consecutive frames bigger than the remembered hand allows
        self.alien = False  # once bigger than the remembered hand on its own: not the hand
        self.proven = False  # it has made a stroke (a hand, not a still object)
        self.jitter = 0.0  # px, EMA of the measured centre's second difference (noise)
        self.run = 0  # consecutive frames of one non-none direction (``run_dir``)
        self.run_dir: Gesture = "none"
        self.merged = False  # its blob has absorbed another blob (not merely grown)
        self.ids: set[int] = set()  # component labels (previous frame) of its blob
        self.blind = False  # acquired before the background was known (any blue was glove)
        self.proof_area: float | None = None  # its area (px^2) when it made its first stroke
        self.suspect = False  # on an object that came in through the border, never still
        self.at_border = False  # its blob touches the image border (cut off: centre unsure)
        # ... the directions pointing inward from the borders it touches (detector._inward)
        self.border_dirs: set[Gesture] = set()
        self.via_border = False  # its object came in through the border (objects.py)
        self.deferred: tuple[Gesture, int] | None = None  # (inward stroke held back, frame)
        self.replay = 0  # frames the deferred stroke is still reported
        self.returned = False  # acquired as the proven hand coming back into view (.returning)
        self.carried = 0  # merged frames in a row a stroke was carried through (.carry)
        self.rest_at: int | None = None  # last frame its object was seen at rest (.reborn)
        self.saw_still = False  # its blob stood still since acquired (.first_proof)
        self.crept = 0  # frames the drift block still holds after a run (.left_view)
        # per measured frame over the baseline: found by the glove's template (.left_view)
        self.looks: deque[bool] = deque(maxlen=cfg.baseline + 1)
        # ... and the borders its blob touched (.left_view)
        self.borders: deque[frozenset[Gesture]] = deque(maxlen=cfg.baseline + 1)

    def predict(self) -> tuple[float, float]:
        return self.x + self.vx, self.y + self.vy

    def gate(self) -> float:
        """Search radius around the prediction (px): hand size plus the current speed."""
        return 1.6 * self.size + 1.5 * float(np.hypot(self.vx, self.vy)) + 3.0

    def update(self, mx: float, my: float, area: float, size_ok: bool, adopt: bool = False) -> None:
        px, py = self.predict()
        rx, ry = mx - px, my - py
        self.x, self.y = px + self.cfg.alpha * rx, py + self.cfg.alpha * ry
        self.vx += self.cfg.beta * rx
        self.vy += self.cfg.beta * ry
        if adopt:  # a blob that grew by itself (a hand entering the view, a fragment filling)
            self.area = float(np.clip(area, self.area, 1.6 * self.area))
            self.size = float(np.sqrt(max(self.area, 1.0)))
        elif size_ok:  # a merged blob would inflate the hand size and loosen every threshold
            # bounded step: the hand does not change size by a quarter in one frame
            area = float(np.clip(area, 0.8 * self.area, 1.25 * self.area))
            self.area = 0.85 * self.area + 0.15 * area
            self.size = float(np.sqrt(max(self.area, 1.0)))
        self.missed = 0
        self.age += 1
        self.history.append((mx, my))
        self.recent.append((mx, my))
        self._update_jitter()

    def _update_jitter(self) -> None:
        """Track the measurement noise: the second difference of the measured centre is
        ~0 for a hand moving at a steady speed and ~2.5x the jitter of a noisy mask
        (a dim scene's speckled glove), whatever the hand does."""
        if len(self.history) < 3:
            return
        (x0, y0), (x1, y1), (x2, y2) = list(self.history)[-3:]
        acc = max(abs(x2 - 2 * x1 + x0), abs(y2 - 2 * y1 + y0))
        r = self.cfg.jitter_rate
        self.jitter = (1 - r) * self.jitter + r * acc

    def is_still(self) -> bool:
        """True when the last ~1 s of centres stayed within a quarter of the hand size."""
        if len(self.recent) < self.recent.maxlen:  # type: ignore[operator]
            return False
        # (asked two or three times a frame: the spread is kept until a centre comes in,
        # which replaces the deque's first and last entries)
        first, last = self.recent[0], self.recent[-1]
        kept = self._spread_of
        if kept is None or kept[0] is not first or kept[1] is not last:
            pts = np.asarray(self.recent)
            self._spread = float(np.max(np.abs(pts - pts.mean(axis=0))))
            self._spread_of = (first, last)
        return self._spread < 0.25 * self.size

    def coast(self) -> None:
        self.x, self.y = self.predict()
        self.vx *= 0.5
        self.vy *= 0.5
        self.missed += 1
        self.history.clear()  # no direction across a gap in the measurements
        self.boxes.clear()
        self.direction = "none"

    def hold(self) -> None:
        """Keep the position without a trustworthy measurement (glove merged with a
        distractor): no velocity, no direction across the gap."""
        self.vx = self.vy = 0.0
        self.history.clear()
        self.boxes.clear()
        self.direction = "none"

    def translated(self, direction: Gesture, frac: float) -> bool:
        """Whether the blob moved as a whole in ``direction`` over the baseline: both of
        its edges across that axis moved that way by ``frac`` of the centre's shift.

        A stroke carries the whole glove; a blob that grows or shrinks (a resting glove
        fading into the background and filling out again, a fragment joining it) moves
        its centre with one edge only. True when the boxes do not cover the baseline."""
        if direction == "none" or len(self.boxes) < len(self.history) or len(self.boxes) < 2:
            return True
        (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = self.boxes[0], self.boxes[-1]
        (cx0, cy0), (cx1, cy1) = self.history[0], self.history[-1]
        if direction in ("left", "right"):
            sign = 1.0 if direction == "right" else -1.0
            edges, centre = (bx0 - ax0, bx1 - ax1), cx1 - cx0
        else:
            sign = 1.0 if direction == "down" else -1.0
            edges, centre = (by0 - ay0, by1 - ay1), cy1 - cy0
        need = frac * sign * centre
        return all(sign * e >= need for e in edges)

    def classify(self, allow_onset: bool) -> Gesture:
        """Direction of the recent motion with hysteresis; ``none`` when still or unsure."""
        cfg = self.cfg
        if self.age < cfg.warmup or len(self.history) <= cfg.baseline:
            self.direction = "none"
            return "none"
        (x0, y0), (x1, y1) = self.history[0], self.history[-1]
        vx, vy = (x1 - x0) / cfg.baseline, (y1 - y0) / cfg.baseline
        along = {"left": -vx, "right": vx, "up": -vy, "down": vy}
        if self.direction != "none":
            # A stroke is over when the hand has slowed to a fraction of its top speed,
            # whatever that speed was: a fast stroke ends long before it stops dead.
            speed = along[self.direction]
            self.peak = max(self.peak, speed)
            if speed >= max(cfg.off * self.size, cfg.release_frac * self.peak):
                return self.direction
            # Released. The same frame may not start a new stroke: the hand is still
            # decelerating through the onset speed, and a re-onset there (its peak reset
            # to this slow speed) would stretch every stroke by a frame or two.
            self.armed = not cfg.rearm
        self.direction = "none"
        ax, ay = abs(vx), abs(vy)
        major, minor = max(ax, ay), min(ax, ay)
        # a noisy centre must move further before it counts as a stroke
        thr = max(cfg.on * self.size, cfg.min_px, cfg.jitter_k * self.jitter)
        if major < thr:
            self.armed = True  # slowed below the onset speed: the stroke is over
        onset = allow_onset and self.armed
        if onset and major >= thr and major >= cfg.dominance * minor:
            if ax >= ay:
                self.direction = "left" if vx < 0 else "right"
            else:
                self.direction = "up" if vy < 0 else "down"
            self.peak = major
        return self.direction
