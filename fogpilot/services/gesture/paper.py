"""The paper's detector (section IV), reproduced as ``--mode paper``.

Stages, in the paper's order: HSV blue mask, the masked image ``I(f) = I(t) - I(m)``
(everything but blue set to black), grey, Gaussian blur (eq. 9), opening, Otsu threshold
(eqs. 6-8) -> binary image; the oriented-gradient response ``G(x, y, theta)`` = the
chi-squared distance (eq. 10) between the histograms of the two half-discs of a disc at
angle theta; the 5-point second-order Savitzky-Golay smoothing of eq. 12 along the edge
(orthogonal to the gradient direction); the position = the response-weighted centre of
``G``, compared with the previous frame's to give the direction of motion.

The paper gives no numbers for the HSV range, disc radius or motion threshold; the values
below are the usual ones for a blue glove. ``G`` is computed at a quarter of the frame
size (the binary image is downsampled first) to keep offline evaluation tractable.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from fogpilot.schemas.messages import Gesture
from fogpilot.services.gesture.types import FrameResult, Image

SG5 = np.array([-3.0, 12.0, 17.0, 12.0, -3.0], np.float32) / 35.0  # eq. 12
_EPS = 1e-6


@dataclass(frozen=True)
class PaperConfig:
    """HSV range in OpenCV units; radius in px at the response scale; threshold px/frame."""

    lower: tuple[int, int, int] = (100, 80, 50)
    upper: tuple[int, int, int] = (130, 255, 255)
    blur: int = 5
    opening: int = 5
    radius: int = 5
    response_scale: int = 4
    motion_px: float = 3.0  # px/frame at full resolution
    thetas: tuple[float, ...] = (0.0, 45.0, 90.0, 135.0)  # deg


def half_disc_kernels(
    radius: int, theta_deg: float
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Normalised kernels of the two half-discs split by a line at ``theta_deg``."""
    r = radius
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1].astype(np.float32)
    disc = (xx**2 + yy**2) <= r * r
    th = np.deg2rad(theta_deg)
    side = xx * np.sin(th) - yy * np.cos(th)  # signed distance to the splitting line
    a = (disc & (side > 0)).astype(np.float32)
    b = (disc & (side < 0)).astype(np.float32)
    return a / max(float(a.sum()), 1.0), b / max(float(b.sum()), 1.0)


def chi2_binary(p: Image, q: Image) -> Image:
    """Eq. 10 for two-bin histograms (fraction of 1s ``p`` and ``q`` in the half-discs)."""
    d2 = (p - q) ** 2
    out: Image = (0.5 * (d2 / (p + q + _EPS) + d2 / ((1 - p) + (1 - q) + _EPS))).astype(np.float32)
    return out


def oriented_gradient(binary: Image, radius: int, thetas: tuple[float, ...]) -> Image:
    """max over theta of SG-smoothed ``G(x, y, theta)`` on a 0/1 float image."""
    best: Image = np.zeros(binary.shape, np.float32)
    for th in thetas:
        ka, kb = half_disc_kernels(radius, th)
        g: Image = chi2_binary(cv2.filter2D(binary, -1, ka), cv2.filter2D(binary, -1, kb))
        # smooth along the edge, i.e. orthogonal to the gradient direction theta
        along_x = abs(np.cos(np.deg2rad(th))) >= abs(np.sin(np.deg2rad(th)))
        ident = np.array([1.0], np.float32)
        g = cv2.sepFilter2D(g, -1, SG5 if along_x else ident, ident if along_x else SG5)
        np.maximum(best, g, out=best)
    return best


class PaperDetector:
    """The paper's per-frame pipeline."""

    def __init__(self, cfg: PaperConfig | None = None) -> None:
        self.cfg = cfg or PaperConfig()
        self._open = cv2.getStructuringElement(cv2.MORPH_RECT, (self.cfg.opening,) * 2)
        self.reset()

    def reset(self) -> None:
        self.prev: tuple[float, float] | None = None

    def binary(self, frame: Image) -> Image:
        """HSV mask -> masked image -> grey -> blur -> opening -> Otsu (0/255)."""
        hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
        mask = cv2.inRange(hsv, self.cfg.lower, self.cfg.upper)
        masked = cv2.bitwise_and(frame, frame, mask=mask)
        grey = cv2.cvtColor(masked, cv2.COLOR_BGR2GRAY)
        grey = cv2.GaussianBlur(grey, (self.cfg.blur, self.cfg.blur), 0)
        grey = cv2.morphologyEx(grey, cv2.MORPH_OPEN, self._open)
        _, out = cv2.threshold(grey, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        return out

    def _direction(self, x: float, y: float) -> Gesture:
        prev, self.prev = self.prev, (x, y)
        if prev is None:
            return "none"
        dx, dy = x - prev[0], y - prev[1]
        if max(abs(dx), abs(dy)) < self.cfg.motion_px:
            return "none"
        if abs(dx) >= abs(dy):
            return "left" if dx < 0 else "right"
        return "up" if dy < 0 else "down"

    def process(self, frame: Image, scale: float = 1.0) -> FrameResult:
        binary = self.binary(frame)
        s = self.cfg.response_scale
        small = (
            cv2.resize(
                binary, (frame.shape[1] // s, frame.shape[0] // s), interpolation=cv2.INTER_AREA
            ).astype(np.float32)
            / 255.0
        )
        g = oriented_gradient(small, self.cfg.radius, self.cfg.thetas)
        m = cv2.moments(g)
        if m["m00"] < 1.0:  # no blue edge at all
            self.prev = None
            return FrameResult(mask=binary, scale=1.0)
        x, y = m["m10"] / m["m00"] * s * scale, m["m01"] / m["m00"] * s * scale
        area = float(cv2.countNonZero(binary)) * scale * scale
        raw = self._direction(x, y)
        return FrameResult(True, float(x), float(y), area, raw, 1.0, False, binary, scale)
