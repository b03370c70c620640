"""Glove segmentation of the robust detector: exposure, white balance, colour mask.

Per frame, on the analysis image (BGR uint8, a few hundred px wide):

1. exposure: a slow gain (EMA) that brings the scene's bright pixels to a fixed level, so
   a dim scene's glove (value ~30 of 255) is measured on the same scale as a lit one;
2. white balance from the near-neutral pixels (grey-world on neutrals only), followed
   fast (an auto white balance swings or jumps) while the exposure gain follows slowly;
3. HSV, back-projection of the adaptive hue/saturation model (:mod:`.colour`) or, near
   the clipping level, a pale cyan-blue (a sunlit glove whose blue channel clipped) that
   the camera's own pixel has, not only the corrected one (``clip_raw_chroma``), a
   value floor, a chroma floor above the sensor-noise floor (the glove-coloured rim
   around what passes it kept: ``chroma_grow``), a 3x3 opening.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from fogpilot.services.gesture.cast_drift import CastDrift, CastDriftConfig
from fogpilot.services.gesture.colour import ColourModel, GloveConfig
from fogpilot.services.gesture.types import Image

_KERNEL3 = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))


@dataclass(frozen=True)
class SegmentConfig:
    """Grey levels are 0..255 of the analysis image."""

    like_thr: int = 110  # back-projection level counted as glove (0..255)
    chroma_min: float = 14.0  # grey levels of max(B,G,R) - min(B,G,R), lower bound
    bright_target: float = 170.0  # grey level the 90th percentile of max(B,G,R) is brought to
    max_gain: float = 4.0  # exposure gain ceiling (noise grows with it)
    clip_val: int = 225  # value (0..255) from which a pixel counts as near clipping
    clip_hue_lo: int = 84  # ... and then may be this cyan (OpenCV hue) ...
    clip_sat: int = 25  # ... and this pale, and still be the glove
    # ... when the camera's own pixel has that chroma (max - min of the raw B, G, R; 0:
    # off). Near clipping the colour correction invents a colour: a white sleeve in the
    # sun (raw ~(250, 252, 251)), under the blue-lifting white balance of a warm scene
    # (a pink wall's grey world), became (255, 253, 221), the pale cyan of a clipped
    # glove, and joined the glove's blob to the image border (no onset) on c151000 clip 19.
    clip_raw_chroma: int = 14
    neutral_frac: float = 0.3  # a pixel is near-neutral (white balance) when max - min of
    neutral_add: float = 8.0  # ... B, G, R < neutral_frac * max + neutral_add
    # EMA weights per frame (after the first ``settle_frames`` at ``settle_rate``): the
    # exposure gain follows slowly (flicker and a glove filling the view must not pump
    # it); the white balance, a ratio of means over hundreds of neutral pixels, follows
    # fast: a camera's auto white balance swings within seconds or jumps, and a
    # correction lagging by its 20-frame time constant (rate 0.05) tinted the scene (a
    # pink box turned violet-blue, a slate grey glove-blue, beside the resting hand on
    # tuning seed 801) and swung the glove's own saturation by a third while it rested.
    exposure_rate: float = 0.05
    wb_rate: float = 0.3
    settle_frames: int = 5
    settle_rate: float = 0.3
    # The chroma floor (below: 1.5x the scene's median chroma, ``chroma_min`` to 3x it)
    # rises in a colourful scene as in a dim one and cuts a glove's blurred, darker rim;
    # a small glove (a far hand, ~10 px across, on a red wall) kept only a speck of its
    # core, below the smallest blob. The glove-coloured pixels above ``chroma_min`` that
    # touch what passed are kept, this many px out from it (0: off; the rim of a glove
    # at the analysis resolution is about one px). OFF by default: alone it took the small
    # tuning set (seeds 970-973) from 94.4 to 100 % (with look_grown), net zero on 10 sky
    # clips, but merged with the mixed-condition rules it made a wrong command on tuning
    # seed 600 clip_012 (a "right" 4 frames before a left stroke); 1 turns it on.
    chroma_grow: int = 0
    # White balance checked against the scene's own cast change (:mod:`.cast_drift`): a
    # neutral estimate that moves the correction against the change of the whole frame's
    # channel medians is a coloured surface the cast brought near grey (a red retina
    # photo under a cold cast lifted blue, and a warm sleeve merged with the glove on
    # tuning seed 986 clip_002); the balance then follows the scene's change instead.
    # Measured: seed 986 (white_balance + mixed) 47 -> 50 of 82 strokes, seed 987 62 of
    # 82 either way, seed 600 198 of 213 either way, seeds 151000 + 157000 409 -> 410 of
    # 437; no wrong command added. False: the neutral estimate alone.
    cast_drift: bool = True
    cast_drift_cfg: CastDriftConfig = CastDriftConfig()


@dataclass(frozen=True)
class Segmented:
    """The corrected, smoothed BGR image, its HSV, glove likelihood (0..255) and binary
    mask (0/255)."""

    bgr: Image
    hsv: Image
    like: Image
    mask: Image


def median_u8(img: Image) -> float:
    """Median of a uint8 image from its histogram (the lower middle value)."""
    cdf = np.cumsum(cv2.calcHist([np.ascontiguousarray(img)], [0], None, [256], [0, 256]).ravel())
    return float(np.searchsorted(cdf, 0.5 * cdf[-1]))


def _grow_into(seed: Image, colour: Image, chroma: Image, floor: float, steps: int) -> Image:
    """``seed`` (0/255) grown by up to ``steps`` px into the ``colour`` pixels whose
    chroma is at least ``floor`` (``seed`` lies within them: its floor is higher)."""
    allowed = cv2.bitwise_and(colour, cv2.inRange(chroma, int(floor), 255))
    out = seed
    for _ in range(steps):
        out = cv2.bitwise_and(cv2.dilate(out, _KERNEL3), allowed)
    return out


def sample4(img: Image) -> Image:
    """``img[::4, ::4]`` as a contiguous image. A colour image whose sides are multiples
    of 4 is reduced by OpenCV's nearest neighbour, which takes exactly those pixels
    (~6 against ~20 us for numpy's strided copy at 320x240)."""
    h, w = img.shape[:2]
    if img.ndim == 3 and h % 4 == 0 and w % 4 == 0:
        out: Image = cv2.resize(img, (w // 4, h // 4), interpolation=cv2.INTER_NEAREST)
        return out
    return np.ascontiguousarray(img[::4, ::4])


class Segmenter:
    """Exposure- and white-balance-corrected colour segmentation; stateful (EMAs)."""

    def __init__(self, glove: GloveConfig, cfg: SegmentConfig | None = None) -> None:
        self.glove = glove
        self.cfg = cfg or SegmentConfig()
        self.colour = ColourModel(glove)
        self.gains = np.ones(3, np.float32)  # per-channel B, G, R multipliers (both below)
        self.balance = np.ones(3, np.float32)  # white balance, B, G, R (mean about 1)
        self.exposure = 1.0  # exposure gain (>= 1)
        self.frames = 0
        self.drift = CastDrift(self.cfg.cast_drift_cfg)

    def _correct(self, small: Image) -> Image:
        """Apply the exposure gain and the white balance (one 3x3 transform).

        White balance comes from the near-grey pixels: plain grey-world turns a white
        wall blue behind an orange shirt; the mean of the pixels that are already almost
        neutral measures only the colour cast. Exposure lifts only (gain >= 1): a sunlit,
        washed-out scene is not made darker, its glove is already as bright as it gets.
        A frame without enough neutral pixels keeps the last white balance.
        """
        # A 1/16 sample, in uint8 OpenCV calls (numpy reductions over (n, 3) cost ~0.6 ms).
        sub = sample4(small)
        b, g, r = cv2.split(sub)
        hi = cv2.max(cv2.max(b, g), r)
        spread = cv2.subtract(hi, cv2.min(cv2.min(b, g), r))
        lim = cv2.addWeighted(hi, self.cfg.neutral_frac, hi, 0.0, self.cfg.neutral_add)
        neutral = cv2.bitwise_and(
            cv2.compare(spread, lim, cv2.CMP_LT), cv2.threshold(hi, 10, 255, cv2.THRESH_BINARY)[1]
        )
        balance = self.balance
        measured = None
        if cv2.countNonZero(neutral) >= 50:
            mean = np.asarray(cv2.mean(sub, neutral)[:3], np.float32) + 1.0
            measured = np.clip(float(mean.mean()) / mean, 0.75, 1.33).astype(np.float32)
            balance = measured
        if self.cfg.cast_drift:
            balance = self.drift.balance(sub, measured, self.balance)
        # A dark scene is lifted, but never so far that its brightest pixels (a lit
        # glove in front of a night sky) clip: clipped blue loses its saturation.
        cdf = np.cumsum(cv2.calcHist([hi], [0], None, [256], [0, 256]).ravel())
        p90, p99 = (float(v) for v in np.searchsorted(cdf, (0.9 * cdf[-1], 0.995 * cdf[-1])))
        gain = min(self.cfg.bright_target / (p90 + 1.0), 250.0 / (p99 + 1.0))
        cfg = self.cfg
        settling = self.frames < cfg.settle_frames
        er = cfg.settle_rate if settling else cfg.exposure_rate
        wr = cfg.settle_rate if settling else cfg.wb_rate
        self.exposure = (1 - er) * self.exposure + er * float(np.clip(gain, 1.0, cfg.max_gain))
        self.balance = ((1 - wr) * self.balance + wr * balance).astype(np.float32)
        self.gains = (self.balance * self.exposure).astype(np.float32)
        self.frames += 1
        return cv2.transform(small, np.diag(self.gains).astype(np.float32))

    def _with_raw_chroma(self, clipped: Image, small: Image) -> Image:
        """``clipped`` (0/255) where the camera's own chroma (max - min of the uncorrected
        B, G, R, smoothed like ``segment``'s image) reaches ``clip_raw_chroma``: a colour
        there is the scene's, not one the white balance gave a clipped white. Worked out
        only over the candidates' bounding box (a few ten us)."""
        x, y, w, h = cv2.boundingRect(clipped)
        # (one px more each side for the blur, so the box's rim is smoothed as a whole
        # frame's would be)
        hh, ww = clipped.shape[:2]
        x0, y0, x1, y1 = max(x - 1, 0), max(y - 1, 0), min(x + w + 1, ww), min(y + h + 1, hh)
        smooth = cv2.blur(small[y0:y1, x0:x1], (3, 3))[y - y0 : y - y0 + h, x - x0 : x - x0 + w]
        b, g, r = cv2.split(smooth)
        spread = cv2.subtract(cv2.max(cv2.max(b, g), r), cv2.min(cv2.min(b, g), r))
        out: Image = clipped  # (a fresh image of this frame's: changed in place)
        box = out[y : y + h, x : x + w]
        box &= cv2.inRange(spread, self.cfg.clip_raw_chroma, 255)
        return out

    def _clipped(self, hue: Image, sat: Image, val: Image) -> Image:
        """0/255: the pale cyan-blue pixels near the clipping level (``clip_*``): the
        3-channel ``inRange`` of the HSV image as the AND of its three planes' ranges,
        the hue and saturation ones only when a pixel is that bright (~0.03 ms less)."""
        cfg = self.cfg
        out: Image = cv2.inRange(val, cfg.clip_val, 255)
        if cv2.countNonZero(out):
            out = cv2.bitwise_and(out, cv2.inRange(sat, cfg.clip_sat, 255))
            out = cv2.bitwise_and(out, cv2.inRange(hue, cfg.clip_hue_lo, int(self.glove.hue_hi)))
        return out

    def segment(self, small: Image) -> Segmented:
        smooth = cv2.blur(self._correct(small), (3, 3))  # sensor noise scrambles hue
        self.colour.tick(self.gains)  # a jump of the correction relaxes a narrowed model
        hsv = cv2.cvtColor(smooth, cv2.COLOR_BGR2HSV)
        # (the H, S and V planes taken out once: a channel view passed to OpenCV is copied
        # at each call; the back-projection and the clipping test share them)
        hue, sat, val = (cv2.extractChannel(hsv, i) for i in range(3))
        like = self.colour.likelihood(hsv, hue, sat)
        _, mask = cv2.threshold(like, self.cfg.like_thr, 255, cv2.THRESH_BINARY)
        # Strong light clips the blue channel first while green keeps rising: a washed-out
        # glove turns pale cyan. Near the clipping level such pixels count as blue (the
        # chroma floor below still keeps white and grey out).
        clipped = self._clipped(hue, sat, val)
        if self.cfg.clip_raw_chroma > 0 and cv2.countNonZero(clipped):
            clipped = self._with_raw_chroma(clipped, small)
        mask = cv2.bitwise_or(mask, clipped)
        # Chroma (max - min of B, G, R = S * V / 255) must stand out of the noise floor:
        # in a dim, noisy scene grey pixels get a random hue and a high saturation.
        chroma = cv2.multiply(sat, val, scale=1.0 / 255.0)
        floor = median_u8(chroma[::4, ::4])  # a histogram: np.median sorts (~30 us)
        c_min = float(np.clip(1.5 * floor, self.cfg.chroma_min, 3 * self.cfg.chroma_min))
        chroma_ok = cv2.inRange(chroma, int(c_min), 255)
        val_ok = cv2.inRange(val, int(self.glove.val_min), 255)
        colour = cv2.bitwise_and(mask, val_ok)
        mask = cv2.bitwise_and(colour, chroma_ok)
        if self.cfg.chroma_grow > 0 and c_min > self.cfg.chroma_min:
            mask = _grow_into(mask, colour, chroma, self.cfg.chroma_min, self.cfg.chroma_grow)
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _KERNEL3)
        return Segmented(smooth, hsv, like, mask)
