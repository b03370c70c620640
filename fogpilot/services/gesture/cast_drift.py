"""A check of the grey-world white balance against the cast change the whole scene shows.

The white balance is measured on the near-neutral pixels, and nothing tells a grey under
a cast from a coloured surface that the cast has brought near grey: a red retina photo
under a cold cast (raw ~(110, 110, 146) BGR) passes the near-neutral test, and its "grey
world" says the scene is warm. The correction then lifts blue while the camera's cast
is already blue: a warm sleeve became glove-coloured and merged with the glove (tuning
seed 986 clip_002, 6 of 9 strokes).

What a camera's cast does is known, though: it scales each channel of every pixel. In
a scene that stays put, the per-channel medians of the whole frame (a moving hand or a
mover is a small part of it) change by exactly the cast's change, whatever colour the
scene is. So the balance must change the opposite way to those medians. A neutral
estimate that moves the correction against that (it raises the gain of the channel the
whole scene got brighter in, relative to the others) by at least ``min_against``, while
the scene's cast has moved by at least ``min_drift``, is taken for a coloured surface and
not used; the balance then follows the scene's own change from the last trusted
estimate (the anchor). The first estimate is the first anchor; the anchor moves to an
estimate that agrees at most once per ``anchor_frames``, so a slow wrong drift cannot
step past the check one small change at a time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from fogpilot.services.gesture.types import Image

Vec3 = NDArray[np.float32]


@dataclass(frozen=True)
class CastDriftConfig:
    """Drifts are centred logs of per-channel ratios (0.1: about a 10 % cast change)."""

    min_drift: float = 0.1  # the scene's cast change (norm) from which the check applies
    # ... and the part of the estimate's change against the scene's from which it is
    # rejected: a one-frame jump of one channel's median (a dim, flickering, JPEG scene
    # of tuning seed 987) must not overturn an estimate that hardly moved
    min_against: float = 0.05
    anchor_frames: int = 30  # an agreeing estimate becomes the anchor at most this often
    lo: float = 0.75  # bounds of a balance that follows the scene's change
    hi: float = 1.33  # (as the neutral estimate's)


def channel_medians(sub: Image) -> Vec3:
    """Per-channel medians (B, G, R) of a small BGR image, from histograms, plus 1."""
    hists = np.stack([cv2.calcHist([sub], [c], None, [256], [0, 256]).ravel() for c in range(3)])
    cdf = np.cumsum(hists, axis=1)
    out: Vec3 = (np.count_nonzero(cdf < 0.5 * cdf[:, -1:], axis=1) + 1.0).astype(np.float32)
    return out


def _centred_log(v: Vec3) -> tuple[float, float, float]:
    b, g, r = (math.log(float(x)) for x in v)
    m = (b + g + r) / 3.0
    return (b - m, g - m, r - m)


def _dot(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class CastDrift:
    """Stateful: the anchor (scene medians and the balance trusted there) and its age."""

    def __init__(self, cfg: CastDriftConfig) -> None:
        self.cfg = cfg
        self.anchor: tuple[Vec3, Vec3] | None = None
        self.age = 0
        self.rejected = 0  # frames whose neutral estimate went against the scene (diagnosis)
        self.following = False  # the last estimate was rejected: follow the scene's change

    def balance(self, sub: Image, measured: Vec3 | None, current: Vec3) -> Vec3:
        """The balance to follow this frame, ``sub`` a small sample of the camera's frame:
        ``measured`` (the neutral estimate, None when too few neutrals), or the anchor's
        balance moved by the scene's cast change when ``measured`` goes against that
        change. Without an estimate: ``current``, or the anchor's balance moved by the
        scene's change while the last one was rejected (the surface that was taken for
        grey has left the near-neutral range, the cast still changes: a held correction
        would stay on the cast's far side). The medians are taken only when needed: an
        estimate that hardly moved from the anchor's cannot go against anything."""
        if self.anchor is None:
            # (the first estimate is the first anchor: the balance before it is no
            # measurement, only the default, so nothing can contradict it)
            if measured is None:
                return current
            self.anchor, self.age = (channel_medians(sub), measured), 0
        self.age += 1
        med_a, bal_a = self.anchor
        if measured is None:
            if not self.following:
                return current
            return self._follow(bal_a, _centred_log(med_a / channel_medians(sub)))
        change = _centred_log(measured / bal_a)  # how the estimate moves the correction
        medians: Vec3 | None = None
        if math.sqrt(_dot(change, change)) >= self.cfg.min_against:
            medians = channel_medians(sub)
            drift = _centred_log(med_a / medians)  # how the correction should have moved
            size = math.sqrt(_dot(drift, drift))
            if size >= self.cfg.min_drift and -_dot(drift, change) / size >= self.cfg.min_against:
                self.rejected += 1
                self.following = True
                return self._follow(bal_a, drift)
        self.following = False
        if self.age >= self.cfg.anchor_frames:
            self.anchor, self.age = (
                (channel_medians(sub) if medians is None else medians, measured),
                0,
            )
        return measured

    def _follow(self, bal_a: Vec3, drift: tuple[float, float, float]) -> Vec3:
        follow = bal_a * np.exp(np.asarray(drift, np.float32))
        out: Vec3 = np.clip(follow / follow.mean(), self.cfg.lo, self.cfg.hi).astype(np.float32)
        return out
