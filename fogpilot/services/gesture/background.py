"""The robust detector's background: the known, still background of the corrected image.

It is learned selectively (only where the image matches it), so an arm or a glove passing
in front of a blue book does not smear into it and the book is background again the
moment it is uncovered. A pixel becomes known background once it has matched for
``bg_static`` frames in a row; a pixel that differs for ``bg_replace`` frames is a
lasting change (an object put down) and its background is replaced. A still blue object
(book, flag, a wall behind the hand) thus drops out of the glove's blob, so a glove
touching or passing in front of it stays a blob of its own; until the background is
known (the first frames) every pixel may be the glove. Nothing is learned under the
confirmed track (the detector's freeze box: a resting hand does not fade away), and the
comparison is made after a per-channel gain (flicker and auto exposure change the whole
frame); with a big blue object in view, the gain of the pixels that are not
glove-coloured when it fits the still scene plainly better (:mod:`.bg_gain`).

The switches are the ``bg_*`` fields of :class:`.detector.RobustConfig`.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING

import cv2
import numpy as np

from fogpilot.services.gesture.ghosts import covered_by
from fogpilot.services.gesture.segment import median_u8, sample4
from fogpilot.services.gesture.steady import matched_for, ones_where
from fogpilot.services.gesture.types import Image

if TYPE_CHECKING:
    from fogpilot.services.gesture.detector import RobustConfig


Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (end exclusive)

# median / 25 % point of max(|n1|, |n2|, |n3|), n Gaussian: F^3 = 0.5 -> 1.265 sigma,
# F^3 = 0.25 -> 0.896 sigma (F the half-normal CDF)
_MAX3_MEDIAN_OVER_Q25 = 1.265 / 0.896


def channel_max(img: Image) -> Image:
    """Per-pixel largest of the channels of a 3-channel uint8 image."""
    b, g, r = cv2.split(img)
    out: Image = cv2.max(cv2.max(b, g), r)
    return out


def any_above(img: Image, level: int) -> Image:
    """0/255: the pixels of a 3-channel uint8 image with any channel above ``level``
    (0..254). The channels are thresholded as one plane of bytes, and a pixel's grey
    level (``cvtColor``, weights of at least 29/255 each) of those 0/255 flags is not 0
    exactly when one of them is set: ~15 us cheaper than a 3-channel inRange at 320x240."""
    h, w = img.shape[:2]
    flags = cv2.threshold(img.reshape(h, w * 3), level, 255, cv2.THRESH_BINARY)[1]
    grey = cv2.cvtColor(flags.reshape(h, w, 3), cv2.COLOR_BGR2GRAY)
    out: Image = cv2.threshold(grey, 0, 255, cv2.THRESH_BINARY)[1]
    return out


def within(diff: Image, thr: float) -> Image:
    """0/255: the pixels of a 3-channel uint8 ``diff`` whose every channel is not above
    ``thr``: the complement of ``cv2.threshold(channel_max(diff), thr, 255,
    THRESH_BINARY)``, which compares a uint8 image with ``floor(thr)``."""
    lim = min(math.floor(thr), 255)
    if lim < 0:  # (inRange would saturate a negative bound to 0)
        return np.zeros(diff.shape[:2], np.uint8)
    if lim >= 255 or not diff.flags.c_contiguous:
        out: Image = cv2.inRange(diff, (0, 0, 0), (lim, lim, lim))
        return out
    return cv2.bitwise_not(any_above(diff, lim))


def set_where(dst: Image, src: Image, where: Image) -> None:
    """``dst`` (float32, 3 channels) takes the values of ``src`` (uint8 or float32) where ``where``
    (0/255) is set, within that mask's bounding box: a masked copy of the whole image,
    with its float conversion, cost ~0.5 ms at 320x240 (what is replaced is usually a
    small region: an object put down, a ghost)."""
    x, y, w, h = cv2.boundingRect(where)
    box = (slice(y, y + h), slice(x, x + w))
    np.copyto(dst[box], src[box], where=where[box][:, :, None] > 0)


# background levels below which a sampled pixel's ratio is too noisy to count (a dark
# pixel's noise is a large fraction of it, clipped at black)
_GAIN_LEVEL = 16
# fraction of the sampled pixels that must be clear (not glove-coloured; for the gain
# also of such a level) for their statistics to be used instead of the whole frame's
_CLEAR_MIN = 0.1
# The clear pixels' noise replaces the whole frame's only when that is this many times
# more: a blue car over most of the view makes it tens of times more (2 against 39-62
# grey levels, tuning seed 157000 clip 2); in a dim, noisy scene the two are alike (22
# against 29, seed 600 clip 12, where the clear pixels' lower figure let more speckle
# through and a track on it made a wrong command)
_CLEAR_GAP = 2.0
# ... looked at only when glove-coloured pixels cover this fraction of the view (a blue
# car or shirt several times the hand; else they hardly move the whole frame's figures
# and the clear pixels' cost nothing)
_CLEAR_BIG = 0.1


def _sample8(img: Image) -> Image:
    """``img[::8, ::8]`` as a contiguous image (OpenCV's nearest-neighbour reduction
    when the sides are multiples of 8, as :func:`.segment.sample4`)."""
    h, w = img.shape[:2]
    if h % 8 == 0 and w % 8 == 0:
        out: Image = cv2.resize(img, (w // 8, h // 8), interpolation=cv2.INTER_NEAREST)
        return out
    return np.ascontiguousarray(img[::8, ::8])


def clear_gain(bgr: Image, bg8: Image, clear: Image) -> list[float] | None:
    """Per-channel brightness gain of ``bgr`` over the background ``bg8`` (uint8 BGR):
    the median of ``(frame + 1) / (background + 1)`` (to 1/128) over every eighth pixel
    each way that is ``clear`` (0/255, not glove-coloured) with a background level of
    at least ``_GAIN_LEVEL``; None when a channel has fewer than ``_CLEAR_MIN`` of the
    sample.

    A global change (flicker, auto exposure, the white balance following the scene)
    scales every pixel alike, so the median is that scale; a blue car or shirt, however
    much of the view it covers, is not counted, and anything else only while it
    covers less than half of what is left. (Histograms of the ratio in uint8: ~4x
    cheaper than numpy medians of the float ratios.)"""
    back = _sample8(bg8)
    one = (1.0, 1.0, 1.0, 0.0)
    ratio = cv2.divide(cv2.add(_sample8(bgr), one), cv2.add(back, one), scale=128.0)
    keep = _sample8(clear)
    levels = cv2.split(cv2.threshold(back, _GAIN_LEVEL - 1, 255, cv2.THRESH_BINARY)[1])
    need = _CLEAR_MIN * keep.size
    gains: list[float] = []
    for c in range(3):
        hist = cv2.calcHist([ratio], [c], cv2.bitwise_and(levels[c], keep), [256], [0, 256])
        cdf = np.cumsum(hist.ravel())
        if cdf[-1] < need:
            return None
        gains.append(float(np.searchsorted(cdf, 0.5 * cdf[-1])) / 128.0)
    return gains


def clear_noise(d1: Image, clear: Image) -> float | None:
    """Median of the sampled largest channel difference ``d1`` (uint8) over the pixels
    that are ``clear`` (0/255, same shape); None when fewer than ``_CLEAR_MIN`` are."""
    hist = cv2.calcHist(
        [np.ascontiguousarray(d1)], [0], np.ascontiguousarray(clear), [256], [0, 256]
    )
    cdf = np.cumsum(hist.ravel())
    if cdf[-1] < _CLEAR_MIN * d1.size:
        return None
    return float(np.searchsorted(cdf, 0.5 * cdf[-1]))


class Background:
    """Per-pixel background state; ``foreground()`` once per frame."""

    def __init__(self, cfg: RobustConfig) -> None:
        self.cfg = cfg
        self.bg: Image | None = None  # float32 BGR background of the corrected image
        self.bg8: Image | None = None  # the same, uint8 (what is compared)
        self.stable: Image | None = None  # uint8 frames each pixel has matched the background
        self.known: Image | None = None  # 0/255: pixels whose background is known
        self.changed: Image | None = None  # uint8 frames each pixel has differed from it
        self.ghost: Image | None = None  # uint8 frames a pixel has been still and changed
        # the freeze boxes (the tracked glove) of the last ``bg_ghost_recent`` frames
        self.covered: deque[Box | None] = deque(maxlen=max(cfg.bg_ghost_recent, 1))
        self.first: Image | None = None  # 0/255: background still from the first frame

    def foreground(
        self,
        bgr: Image,
        frames: int,
        freeze: Box | None = None,
        freeze_core: Box | None = None,
        motion: Image | None = None,
        colour: Image | None = None,
        on_still_objects: Callable[[Image], Image] | None = None,
    ) -> Image | None:
        """Pixels (0/255) that may be the glove: all but the known, still background
        (None on the first frame, which only seeds it).

        ``freeze``: the box not learned this frame (the confirmed glove), ``freeze_core``
        the track's own window within it; ``frames``: frames the detector has seen (ghosts
        form only in the first ``bg_ghost_until``); ``motion``/``colour``: this frame's
        motion and colour masks (ghosts); ``on_still_objects``: keeps the ghost candidates
        that lie on objects the tracker saw stand still.
        """
        cfg = self.cfg
        if (
            self.bg is None
            or self.bg8 is None
            or self.bg.shape != bgr.shape
            or self.stable is None
            or self.known is None
            or self.changed is None
        ):
            self.bg = bgr.astype(np.float32)
            self.bg8 = bgr.copy()
            self.stable = np.zeros(bgr.shape[:2], np.uint8)
            self.known = np.zeros(bgr.shape[:2], np.uint8)
            self.changed = np.zeros(bgr.shape[:2], np.uint8)
            self.ghost = np.zeros(bgr.shape[:2], np.uint8)
            self.first = np.full(bgr.shape[:2], 255, np.uint8)
            return None
        # compared in uint8 (a float comparison costs ~0.5 ms more at 320x240)
        gain = self._gain(bgr, self.bg8)
        ref = cv2.transform(self.bg8, np.diag(np.asarray(gain, np.float32)))
        diff = cv2.absdiff(bgr, ref)
        # the largest of the B, G, R differences (``d1``) is needed whole only through
        # its threshold: its noise from the 1/16 sample alone, and a pixel matches when
        # every channel is at most the threshold (one inRange: splitting the image and
        # taking the maxima cost ~0.15 ms more at 320x240; same masks)
        d1 = channel_max(sample4(diff))
        noise = self.noise(d1)
        if (
            cfg.bg_clear_gain
            and cfg.bg_noise * noise > cfg.bg_thr  # (only then does the noise matter)
            and colour is not None
            and colour.shape == bgr.shape[:2]
            and cv2.countNonZero(few := sample4(colour)) >= _CLEAR_BIG * few.size
        ):  # a big blue object in view: its colour biases the whole frame's statistics
            clear = cv2.bitwise_not(colour)
            # the still scene's own gain when it fits that scene better (.bg_gain,
            # which builds on this module's helpers: imported here)
            from fogpilot.services.gesture.bg_gain import quieter_gain

            better = quieter_gain(bgr, self.bg8, clear, gain, d1)
            if better is not None:
                _, diff, d1 = better
                noise = self.noise(d1)
                if cfg.bg_clear_gain_noise:
                    # the still scene quiet at its own gain: a whole-frame median
                    # many times its difference is the blue object's, not noise
                    quiet = clear_noise(d1, sample4(clear))
                    if quiet is not None and noise > _CLEAR_GAP * quiet:
                        noise = quiet
        thr = max(cfg.bg_thr, cfg.bg_noise * noise)
        match = within(diff, thr)
        fg = cv2.bitwise_not(match)
        if freeze is not None:
            x0, y0, x1, y1 = freeze
            free: Image = np.full(bgr.shape[:2], 255, np.uint8)
            free[y0:y1, x0:x1] = 0
            if cfg.bg_ghost > 0 and cfg.bg_ghost_core and freeze_core is not None:
                # a pixel whose background is not known yet is shielded only by the
                # glove's own window: a ghost touching the glove is no part of the hand
                cx0, cy0, cx1, cy1 = freeze_core
                if 0 <= x0 <= cx0 and 0 <= y0 <= cy0 and cx1 <= x1 and cy1 <= y1:
                    # (the window inside the box, as the detector makes them: the same
                    # image written within the box, not four full-frame passes)
                    np.bitwise_not(self.known[y0:y1, x0:x1], out=free[y0:y1, x0:x1])
                    free[cy0:cy1, cx0:cx1] = 0
                else:
                    core = np.full(bgr.shape[:2], 255, np.uint8)
                    core[cy0:cy1, cx0:cx1] = 0
                    unknown = cv2.bitwise_and(core, cv2.bitwise_not(self.known))
                    free = cv2.bitwise_or(free, unknown)
        else:
            free = np.full(bgr.shape[:2], 255, np.uint8)
        self.stable = matched_for(self.stable, match, free, cfg.bg_leak)
        self.changed = cv2.bitwise_and(cv2.add(self.changed, ones_where(free)), fg)
        newly = cv2.threshold(self.stable, cfg.bg_static - 1, 255, cv2.THRESH_BINARY)[1]
        self.known = cv2.bitwise_or(self.known, newly)
        lasting = cv2.threshold(self.changed, cfg.bg_replace - 1, 255, cv2.THRESH_BINARY)[1]
        if 0 < cfg.bg_replace_unknown < cfg.bg_replace:
            lasting = cv2.bitwise_or(lasting, self._uncovered())
        if cv2.countNonZero(lasting):
            set_where(self.bg, bgr, lasting)
            self.known = cv2.bitwise_and(self.known, cv2.bitwise_not(lasting))
            self.changed = cv2.bitwise_and(self.changed, cv2.bitwise_not(lasting))
            if self.first is not None:
                self.first = cv2.bitwise_and(self.first, cv2.bitwise_not(lasting))
        if (
            0 < cfg.bg_ghost
            and frames < cfg.bg_ghost_until
            and motion is not None
            and motion.shape == fg.shape
        ):
            ghosts = self._ghosts(fg, motion, free, colour, on_still_objects)
            if cv2.countNonZero(ghosts):
                # still at their new value for as long as a first-frame pixel must match
                # to be known: known background at that value
                set_where(self.bg, bgr, ghosts)
                self.known = cv2.bitwise_or(self.known, ghosts)
                self.changed = cv2.bitwise_and(self.changed, cv2.bitwise_not(ghosts))
                fg = cv2.bitwise_and(fg, cv2.bitwise_not(ghosts))
                match = cv2.bitwise_not(fg)
        follow = cv2.bitwise_and(match, free)
        cv2.accumulateWeighted(bgr, self.bg, cfg.bg_rate, follow)
        self.bg8 = cv2.convertScaleAbs(self.bg)
        background = cv2.bitwise_and(self.known, match)
        out: Image = cv2.bitwise_not(background)
        return out

    def _gain(self, bgr: Image, bg8: Image) -> list[float]:
        """Per-channel brightness gain of this frame over the background."""
        mf, mb = cv2.mean(bgr), cv2.mean(bg8)
        return [(mf[i] + 1.0) / (mb[i] + 1.0) for i in range(3)]

    def _ghosts(
        self,
        fg: Image,
        motion: Image,
        free: Image,
        colour: Image | None,
        on_still_objects: Callable[[Image], Image] | None,
    ) -> Image:
        """Pixels (0/255) that have been glove-coloured, different from their background
        and still for ``bg_ghost`` frames in a row, outside the tracked glove (``free``):
        a blue object that something covered while the background was learned (the arm
        or the hand resting at the start, known background after ``bg_static`` frames)
        and that is now uncovered: a "ghost", which stayed glove-coloured foreground for
        ``bg_replace`` frames, merged with the hand, and for good once a track touched
        it (its freeze kept it from being replaced). They are known background at once:
        still for as long as a first-frame pixel must match to become known.

        Still means no frame-to-frame change above the motion threshold, which is
        noise-aware (a dim scene's noise changes a pixel every few frames; the hand
        moving over it changes it at once). Only glove-coloured pixels: an arm resting
        on a blue book between strokes learned that fast left a ghost of the book each
        time it moved off. The earlier switch (``bg_replace_unknown``: any pixel not
        known yet that differed for a few frames) also replaced pixels the hand or a
        flickering dim speckle covered for a moment; on a dim tuning clip (seed 501
        clip 11) a track then slid onto a speckle cluster: 2 wrong commands (none
        with this rule on that clip).
        """
        assert self.ghost is not None
        cfg = self.cfg
        still = cv2.bitwise_and(cv2.bitwise_and(fg, cv2.bitwise_not(motion)), free)
        if cfg.bg_ghost_recent > 0:
            still = cv2.bitwise_and(still, covered_by(still.shape[:2], self.covered))
        if cfg.bg_ghost_colour and colour is not None:
            still = cv2.bitwise_and(still, colour)
        if cfg.bg_ghost_first and self.first is not None:
            still = cv2.bitwise_and(still, self.first)
        self.ghost = cv2.bitwise_and(cv2.add(self.ghost, 1), still)
        out: Image = cv2.threshold(self.ghost, cfg.bg_ghost - 1, 255, cv2.THRESH_BINARY)[1]
        if cv2.countNonZero(out):
            if cfg.bg_ghost_objects and on_still_objects is not None:
                out = on_still_objects(out)
            self.ghost = cv2.bitwise_and(self.ghost, cv2.bitwise_not(out))
            if self.first is not None:
                self.first = cv2.bitwise_and(self.first, cv2.bitwise_not(out))
        return out

    def noise(self, d1: Image) -> float:
        """The background difference of a pixel that matches, from a sample of ``d1``.

        The median when ``bg_noise_q`` is 0.5. A lower quantile, scaled to the median of
        the same noise (the largest of three channels' Gaussian differences: its 25 % point
        is 0.71 of its median), stays the noise while a blue car or a passer-by covers up
        to three quarters of the view, where the median became the car's difference
        (thresholds of 120 grey levels: a resting glove dropped out of the mask)."""
        q = self.cfg.bg_noise_q
        if q >= 0.5:
            return median_u8(d1)
        cdf = np.cumsum(cv2.calcHist([np.ascontiguousarray(d1)], [0], None, [256], [0, 256]))
        return float(np.searchsorted(cdf.ravel(), q * cdf[-1])) * _MAX3_MEDIAN_OVER_Q25

    def _uncovered(self) -> Image:
        """Pixels (0/255) not known yet that have differed from their background guess
        for ``bg_replace_unknown`` frames in a row: the guess is what covered them when
        the detector started (the arm, the moving hand), not the background.

        Compared with that guess, a blue shirt uncovered by the arm differed for
        ``bg_replace`` frames (3 s) and stayed a glove-coloured band merged with the
        hand, which made every stroke of the first seconds ambiguous. Replaced after a
        few frames, the shirt is known background ``bg_static`` frames later, as fast as
        a pixel seen from the start. Sensor noise does not differ frames in a row.
        """
        assert self.changed is not None and self.known is not None
        k = self.cfg.bg_replace_unknown
        soon = cv2.threshold(self.changed, k - 1, 255, cv2.THRESH_BINARY)[1]
        out: Image = cv2.bitwise_and(soon, cv2.bitwise_not(self.known))
        return out
