"""Default ("robust") glove detector.

Per frame, at a reduced analysis resolution (``work_width`` px wide, coordinates mapped
back to the full frame):

1. segmentation (:mod:`.segment`): exposure gain, white balance, adaptive colour model,
   value and chroma floors, opening;
2. a motion cue (grey frame difference) and connected components, used only to acquire
   a track and to notice a still track that sits on a blue object while the hand moves;
3. one track (alpha-beta, constant velocity). Its measurement is a mean shift of a
   hand-sized window over the mask, started at the prediction, so the arm, a fragment of
   noise or a blue object touching the glove pulls the centre only as far as it reaches
   into that window. When the connected components under the window add up to much
   more than the hand's own area (a blue object merged with the glove) the frame is
   ``ambiguous``: the track holds its position instead of following the merged mass,
   and reports no direction (emitting nothing beats emitting a wrong command);
4. direction from the measured displacement over two frames relative to the hand size,
   with onset/release hysteresis (:mod:`.track`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from fogpilot.services.gesture.colour import ColourModel, GloveConfig
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter
from fogpilot.services.gesture.track import Track, TrackConfig
from fogpilot.services.gesture.types import FrameResult, Image


@dataclass(frozen=True)
class RobustConfig:
    """Detector tuning (tuned on synth seeds 0-99 only). Fractions are of the image area."""

    work_width: int = 320  # px of the analysis image
    min_area_frac: float = 0.00008  # smallest blob considered (~6 px at 320x240)
    max_area_frac: float = 0.12  # a blob bigger than this cannot be a hand alone
    window: float = 0.8  # half-side of the measurement window, hand sizes (sqrt area)
    grow: float = 2.0  # blob area / track area above which the glove is "merged"
    min_fill: float = 0.3  # window mask area / track area below which the glove is lost
    motion_thr: int = 14  # grey levels of frame difference counted as motion
    learn_every: int = 3  # frames between colour-model updates from the tracked glove
    segment: SegmentConfig = field(default_factory=SegmentConfig)
    track: TrackConfig = field(default_factory=TrackConfig)


@dataclass(frozen=True)
class _Window:
    """Mask moments in a square window: centre (px), area (px^2), bounds (px)."""

    x: float
    y: float
    area: float
    x0: int
    y0: int
    x1: int
    y1: int


def _window(mask: Image, cx: float, cy: float, half: float) -> _Window:
    hh, ww = mask.shape[:2]
    x0, y0 = max(int(cx - half), 0), max(int(cy - half), 0)
    x1, y1 = min(int(cx + half) + 1, ww), min(int(cy + half) + 1, hh)
    if x1 <= x0 or y1 <= y0:
        return _Window(cx, cy, 0.0, x0, y0, x0, y0)
    m = cv2.moments(mask[y0:y1, x0:x1], binaryImage=True)
    if m["m00"] < 1:
        return _Window(cx, cy, 0.0, x0, y0, x1, y1)
    return _Window(
        x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"], float(m["m00"]), x0, y0, x1, y1
    )


def mean_shift(mask: Image, cx: float, cy: float, half: float, iters: int = 4) -> _Window:
    """Centre of the mask mass a ``2 * half`` px square window settles on from (cx, cy)."""
    win = _window(mask, cx, cy, half)
    for _ in range(iters - 1):
        if win.area < 1 or abs(win.x - cx) + abs(win.y - cy) < 0.25:
            break
        cx, cy = win.x, win.y
        win = _window(mask, cx, cy, half)
    return win


@dataclass(frozen=True)
class _Components:
    """Connected components of the mask (cv2 label image, stats and centroids)."""

    labels: Image
    stats: Image
    centroids: Image


def _components(mask: Image) -> _Components:
    _, labels, stats, cents = cv2.connectedComponentsWithStats(mask, connectivity=8)
    return _Components(labels, stats, cents)


@dataclass
class _Blob:
    label: int
    x: float
    y: float
    area: float
    x0: int
    y0: int
    w: int
    h: int


class RobustDetector:
    """The default detector; ``process(frame)`` per frame, causal."""

    def __init__(self, glove: GloveConfig | None = None, cfg: RobustConfig | None = None) -> None:
        self.glove = glove or GloveConfig()
        self.cfg = cfg or RobustConfig()
        self.reset()

    def reset(self) -> None:
        self.seg = Segmenter(self.glove, self.cfg.segment)
        self.track: Track | None = None
        self.prev_grey: Image | None = None
        self.frames = 0

    @property
    def colour(self) -> ColourModel:
        """The adaptive glove colour model (calibration reads what it learned)."""
        return self.seg.colour

    def _blobs(self, comps: _Components, shape: tuple[int, int]) -> list[_Blob]:
        lo = self.cfg.min_area_frac * shape[0] * shape[1]
        st, ce = comps.stats, comps.centroids
        return [
            _Blob(
                i,
                float(ce[i, 0]),
                float(ce[i, 1]),
                float(st[i, 4]),
                int(st[i, 0]),
                int(st[i, 1]),
                int(st[i, 2]),
                int(st[i, 3]),
            )
            for i in range(1, len(st))
            if st[i, 4] >= lo
        ]

    def _acquire_score(self, b: _Blob, shape: tuple[int, int], motion: Image | None) -> float:
        """How hand-like a blob is: hand-sized, not box-shaped, moving (0: never)."""
        hh, ww = shape
        if motion is None or b.area / (hh * ww) > self.cfg.max_area_frac:
            return 0.0
        fill = b.area / max(b.w * b.h, 1)
        boxy = 1.0 if fill < 0.8 else max(0.0, 1.0 - (fill - 0.8) * 4.0)  # books, flags
        border = 0.5 if (b.x0 == 0 or b.y0 == 0 or b.x0 + b.w >= ww or b.y0 + b.h >= hh) else 1.0
        roi = motion[b.y0 : b.y0 + b.h, b.x0 : b.x0 + b.w]
        moving = float(np.count_nonzero(roi)) / max(b.area, 1.0)
        if moving < 0.08:  # never acquire something that does not move at all
            return 0.0
        return float(boxy * border * (0.05 + min(moving, 1.0)) * np.sqrt(b.area))

    def _challenged(
        self, blobs: list[_Blob], t: Track, shape: tuple[int, int], motion: Image | None
    ) -> bool:
        """True when a still track should give way to another, moving hand-sized blob.

        A still blue book acquired while the hand rested would otherwise hold the track
        for ever; a hand that rests does not lose it, because the challenger must move
        for several frames in a row, be of a similar size and lie outside the track.
        """
        if not t.is_still() or motion is None:
            t.challenger = 0
            return False
        best = 0.0
        for b in blobs:
            inside = abs(b.x - t.x) < t.size and abs(b.y - t.y) < t.size
            if inside or not 0.3 < b.area / t.area < 3.0:
                continue
            roi = motion[b.y0 : b.y0 + b.h, b.x0 : b.x0 + b.w]
            if np.count_nonzero(roi) > 0.3 * b.area:
                best = max(best, self._acquire_score(b, shape, motion))
        t.challenger = t.challenger + 1 if best > 0 else 0
        return t.challenger >= 3

    def _motion(self, small: Image) -> Image | None:
        grey = cv2.cvtColor(small, cv2.COLOR_BGR2GRAY)
        prev, self.prev_grey = self.prev_grey, grey
        if prev is None or prev.shape != grey.shape:
            return None
        _, moving = cv2.threshold(
            cv2.absdiff(grey, prev), self.cfg.motion_thr, 255, cv2.THRESH_BINARY
        )
        return moving

    def _follow(self, mask: Image, comps: _Components, t: Track) -> tuple[_Window | None, bool]:
        """Measure the tracked glove; returns its window (None: lost) and ``ambiguous``.

        The hand's size is the area of the connected components the window settled on,
        not the mask inside the window: a window of the hand's own size cuts off finger
        tips, and a size measured that way shrinks from frame to frame.
        """
        px, py = t.predict()
        half = self.cfg.window * t.size + 0.5 * float(np.hypot(t.vx, t.vy)) + 1.0
        win = mean_shift(mask, px, py, half)
        if win.area < self.cfg.min_fill * t.area:
            t.coast()
            return None, False
        ids = np.unique(comps.labels[win.y0 : win.y1, win.x0 : win.x1])
        area = float(comps.stats[ids[ids > 0], cv2.CC_STAT_AREA].sum())
        if area > self.cfg.grow * t.area:
            t.hold()  # a blue object touches the glove: do not follow the merged mass
            return win, True
        t.update(win.x, win.y, area, size_ok=True)
        return win, False

    def _step_track(self, mask: Image, motion: Image | None) -> tuple[_Window | None, bool]:
        """Update or (re)acquire the track; returns the glove window and ``ambiguous``."""
        shape = (mask.shape[0], mask.shape[1])
        comps = _components(mask)
        blobs = self._blobs(comps, shape)
        t = self.track
        if t is not None:
            win, ambiguous = self._follow(mask, comps, t)
            if t.missed > self.cfg.track.max_missed or self._challenged(blobs, t, shape, motion):
                self.track = None
            else:
                return win, ambiguous
        scored = [(self._acquire_score(b, shape, motion), b) for b in blobs]
        scored = [sb for sb in scored if sb[0] > 0]
        if not scored:
            return None, False
        _, best = max(scored, key=lambda sb: sb[0])
        self.track = Track(best.x, best.y, best.area, self.cfg.track)
        win = _window(mask, best.x, best.y, self.cfg.window * self.track.size + 1.0)
        return win, False

    def process(self, frame: Image) -> FrameResult:
        """Detect the glove in one BGR frame and classify its motion."""
        h, w = frame.shape[:2]
        scale = w / self.cfg.work_width if w > self.cfg.work_width else 1.0
        size = (int(round(w / scale)), int(round(h / scale)))
        small = cv2.resize(frame, size, interpolation=cv2.INTER_AREA) if scale > 1 else frame
        seg = self.seg.segment(small)
        win, ambiguous = self._step_track(seg.mask, self._motion(small))
        self.frames += 1
        t = self.track
        if win is None or t is None:
            return FrameResult(mask=seg.mask, scale=scale)
        raw = "none" if ambiguous else t.classify(allow_onset=True)
        roi = (slice(win.y0, win.y1), slice(win.x0, win.x1))
        if not ambiguous and self.frames % self.cfg.learn_every == 0:
            self.seg.colour.learn(
                np.ascontiguousarray(seg.hsv[roi]), np.ascontiguousarray(seg.mask[roi])
            )
        score = float(np.clip(cv2.mean(seg.like[roi])[0] / 200.0 + 0.3, 0.0, 1.0))
        return FrameResult(
            True,
            t.x * scale,
            t.y * scale,
            t.area * scale * scale,
            raw,
            score * (0.5 if ambiguous else 1.0),
            ambiguous,
            seg.mask,
            scale,
        )
