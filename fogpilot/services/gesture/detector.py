"""Default ("robust") glove detector.

Per frame, at a reduced analysis resolution (``work_width`` px wide, coordinates mapped
back to the full frame):

1. grey-world white balance (slow EMA of per-channel gains, clipped) so a white-balance
   drift does not push the background into the blue band or the glove out of it;
2. HSV, back-projection of the adaptive hue/saturation model (:mod:`.colour`), a value
   floor, a 3x3 opening, connected components;
3. a motion cue (grey frame difference) per component;
4. one track (alpha-beta, constant velocity) with a gate around its prediction: a blob is
   accepted when it is near the prediction and of a similar size; a blob much larger than
   the hand (a distractor merged with the glove) is measured only in a window around the
   prediction and flagged ``ambiguous``; without a track the most hand-like blob (size
   relative to the image, not box-shaped, moving) is acquired;
5. direction from the measured displacement over two frames relative to the hand size,
   with onset/release hysteresis (:mod:`.track`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from fogpilot.services.gesture.colour import ColourModel, GloveConfig
from fogpilot.services.gesture.track import Track, TrackConfig
from fogpilot.services.gesture.types import FrameResult, Image

_KERNEL3 = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))


@dataclass(frozen=True)
class RobustConfig:
    """Detector tuning (tuned on synth seeds 0-99 only). Fractions are of the image area."""

    work_width: int = 320  # px of the analysis image
    min_area_frac: float = 0.00008  # smallest blob considered (~6 px at 320x240)
    max_area_frac: float = 0.12  # a blob bigger than this cannot be a hand alone
    like_thr: int = 110  # back-projection level counted as glove (0..255)
    merge_ratio: float = 2.2  # blob area / track area above which the blob is "merged"
    chroma_min: float = 14.0  # grey levels of max(B,G,R) - min(B,G,R), lower bound
    motion_thr: int = 14  # grey levels of frame difference counted as motion
    learn_every: int = 3  # frames between colour-model updates from the tracked glove
    track: TrackConfig = field(default_factory=TrackConfig)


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
        self.colour = ColourModel(self.glove)
        self.track: Track | None = None
        self.gains = np.ones(3, np.float32)
        self.prev_grey: Image | None = None
        self.frames = 0

    # -- stage 1-2: colour ---------------------------------------------------------
    def _balance(self, small: Image) -> Image:
        """White-balance from the near-grey pixels (grey-world on neutrals only).

        Plain grey-world turns a white wall blue behind an orange shirt; the mean of the
        pixels that are already almost neutral measures only the colour cast.
        """
        px = small[::4, ::4].reshape(-1, 3).astype(np.float32)
        hi, lo = px.max(axis=1), px.min(axis=1)
        neutral = px[(hi - lo < 0.3 * hi + 8) & (hi > 30)]
        if len(neutral) >= 50:
            mean = neutral.mean(axis=0) + 1.0
            target = np.clip(float(mean.mean()) / mean, 0.75, 1.33)
            rate = 0.3 if self.frames < 5 else 0.05  # settle fast, then follow slow drift
            self.gains = ((1 - rate) * self.gains + rate * target).astype(np.float32)
        return cv2.transform(small, np.diag(self.gains).astype(np.float32))

    def _segment(self, small: Image) -> tuple[Image, Image, Image]:
        smooth = cv2.blur(self._balance(small), (3, 3))  # sensor noise scrambles hue
        hsv = cv2.cvtColor(smooth, cv2.COLOR_BGR2HSV)
        like = self.colour.likelihood(hsv)
        _, mask = cv2.threshold(like, self.cfg.like_thr, 255, cv2.THRESH_BINARY)
        # Chroma (max - min of B, G, R = S * V / 255) must stand out of the noise floor:
        # in a dim, noisy scene grey pixels get a random hue and a high saturation.
        chroma = cv2.multiply(hsv[:, :, 1], hsv[:, :, 2], scale=1.0 / 255.0)
        floor = float(np.median(chroma[::4, ::4]))
        c_min = float(np.clip(1.5 * floor, self.cfg.chroma_min, 3 * self.cfg.chroma_min))
        chroma_ok = cv2.inRange(chroma, int(c_min), 255)
        val_ok = cv2.inRange(hsv[:, :, 2], int(self.glove.val_min), 255)
        mask = cv2.bitwise_and(cv2.bitwise_and(mask, val_ok), chroma_ok)
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _KERNEL3)
        return hsv, like, mask

    def _blobs(self, mask: Image) -> tuple[list[_Blob], Image]:
        n, labels, stats, cents = cv2.connectedComponentsWithStats(mask, connectivity=8)
        total = mask.shape[0] * mask.shape[1]
        lo = self.cfg.min_area_frac * total
        blobs = [
            _Blob(i, float(cents[i, 0]), float(cents[i, 1]), float(stats[i, 4]),
                  int(stats[i, 0]), int(stats[i, 1]), int(stats[i, 2]), int(stats[i, 3]))
            for i in range(1, n) if stats[i, 4] >= lo
        ]
        return blobs, labels

    # -- stage 4: track ---------------------------------------------------------------
    def _acquire_score(self, b: _Blob, shape: tuple[int, int], motion: Image | None) -> float:
        hh, ww = shape
        frac = b.area / (hh * ww)
        if frac > self.cfg.max_area_frac:
            return 0.0
        fill = b.area / max(b.w * b.h, 1)
        boxy = 1.0 if fill < 0.8 else max(0.0, 1.0 - (fill - 0.8) * 4.0)  # books, flags
        border = 0.5 if (b.x0 == 0 or b.y0 == 0 or b.x0 + b.w >= ww or b.y0 + b.h >= hh) else 1.0
        if motion is None:
            return 0.0
        roi = motion[b.y0:b.y0 + b.h, b.x0:b.x0 + b.w]
        moving = float(np.count_nonzero(roi)) / max(b.area, 1.0)
        if moving < 0.08:  # never acquire something that does not move at all
            return 0.0
        return float(boxy * border * (0.05 + min(moving, 1.0)) * np.sqrt(b.area))

    def _window_centre(self, labels: Image, b: _Blob, t: Track) -> tuple[float, float, float]:
        """Centre and area of blob ``b`` inside a hand-sized window at the prediction."""
        px, py = t.predict()
        half = 1.1 * t.size + float(np.hypot(t.vx, t.vy))
        x0, y0 = max(int(px - half), 0), max(int(py - half), 0)
        x1, y1 = min(int(px + half) + 1, labels.shape[1]), min(int(py + half) + 1, labels.shape[0])
        win = (labels[y0:y1, x0:x1] == b.label).astype(np.uint8)
        m = cv2.moments(win, binaryImage=True)
        if m["m00"] < 1:
            return px, py, 0.0
        return x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"], float(m["m00"])

    def _match(self, blobs: list[_Blob], t: Track) -> _Blob | None:
        px, py = t.predict()
        gate = t.gate()
        best, best_cost = None, 2.0
        for b in blobs:
            # distance from the prediction to the blob's box: a big merged blob whose
            # centroid is far away still counts when it covers the prediction
            dx = max(b.x0 - px, 0.0, px - (b.x0 + b.w))
            dy = max(b.y0 - py, 0.0, py - (b.y0 + b.h))
            dc = float(np.hypot(b.x - px, b.y - py))
            d = min(dc, float(np.hypot(dx, dy)) + 0.5 * t.size)
            if d > gate:
                continue
            cost = d / gate + 0.35 * abs(float(np.log(max(b.area, 1.0) / t.area)))
            if cost < best_cost:
                best, best_cost = b, cost
        return best

    def _challenged(self, blobs: list[_Blob], matched: _Blob, t: Track,
                    shape: tuple[int, int], motion: Image | None) -> bool:
        """Drop a track that sits still while another hand-sized blob keeps moving.

        A still blue book acquired while the hand rested would otherwise hold the track
        for ever; a hand that rests does not lose it, because the challenger must move
        for several frames in a row and be of a similar size.
        """
        if not t.is_still() or motion is None:
            t.challenger = 0
            return False
        best = 0.0
        for b in blobs:
            if b is matched or not 0.3 < b.area / t.area < 3.0:
                continue
            roi = motion[b.y0:b.y0 + b.h, b.x0:b.x0 + b.w]
            if np.count_nonzero(roi) > 0.3 * b.area:
                best = max(best, self._acquire_score(b, shape, motion))
        t.challenger = t.challenger + 1 if best > 0 else 0
        if t.challenger >= 3:
            self.track = None
            return True
        return False

    def _motion(self, small: Image) -> Image | None:
        grey = cv2.cvtColor(small, cv2.COLOR_BGR2GRAY)
        prev, self.prev_grey = self.prev_grey, grey
        if prev is None or prev.shape != grey.shape:
            return None
        diff = cv2.absdiff(grey, prev)
        _, moving = cv2.threshold(diff, self.cfg.motion_thr, 255, cv2.THRESH_BINARY)
        return moving

    def _step_track(self, blobs: list[_Blob], labels: Image, shape: tuple[int, int],
                    motion: Image | None) -> tuple[_Blob | None, bool]:
        """Update or (re)acquire the track; returns the matched blob and ``ambiguous``."""
        t = self.track
        if t is not None:
            b = self._match(blobs, t)
            if b is None:
                t.coast()
                if t.missed > self.cfg.track.max_missed:
                    self.track = None
                return None, False
            merged = b.area > self.cfg.merge_ratio * t.area
            if merged:
                mx, my, area = self._window_centre(labels, b, t)
            else:
                mx, my, area = b.x, b.y, b.area
            t.update(mx, my, area, size_ok=not merged)
            if self._challenged(blobs, b, t, shape, motion):
                return self._step_track(blobs, labels, shape, motion)
            return b, merged
        scored = [(self._acquire_score(b, shape, motion), b) for b in blobs]
        scored = [sb for sb in scored if sb[0] > 0]
        if not scored:
            return None, False
        _, best = max(scored, key=lambda sb: sb[0])
        self.track = Track(best.x, best.y, best.area, self.cfg.track)
        return best, False

    def process(self, frame: Image) -> FrameResult:
        """Detect the glove in one BGR frame and classify its motion."""
        h, w = frame.shape[:2]
        scale = w / self.cfg.work_width if w > self.cfg.work_width else 1.0
        size = (int(round(w / scale)), int(round(h / scale)))
        small = cv2.resize(frame, size, interpolation=cv2.INTER_AREA) if scale > 1 else frame
        hsv, like, mask = self._segment(small)
        blobs, labels = self._blobs(mask)
        motion = self._motion(small)
        blob, ambiguous = self._step_track(blobs, labels, mask.shape[:2], motion)
        self.frames += 1
        t = self.track
        if blob is None or t is None:
            return FrameResult(mask=mask, scale=scale)
        raw = t.classify(allow_onset=not ambiguous)
        if not ambiguous and self.frames % self.cfg.learn_every == 0:
            roi = (slice(blob.y0, blob.y0 + blob.h), slice(blob.x0, blob.x0 + blob.w))
            sel = (labels[roi] == blob.label).astype(np.uint8) * 255
            self.colour.learn(np.ascontiguousarray(hsv[roi]), sel)
        roi_like = like[blob.y0:blob.y0 + blob.h, blob.x0:blob.x0 + blob.w]
        score = float(np.clip(cv2.mean(roi_like, mask=None)[0] / 200.0 + 0.3, 0.0, 1.0))
        return FrameResult(True, t.x * scale, t.y * scale, t.area * scale * scale, raw,
                           score * (0.5 if ambiguous else 1.0), ambiguous, mask, scale)
