"""Lighting, sensor and codec effects applied to a whole rendered frame.

Each effect is a small object with ``apply(frame, t) -> frame`` where ``t`` is the frame
index; parameters are drawn once from the clip's generator so a clip is deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

U8 = NDArray[Any]  # BGR or grey uint8 image (cv2 typing is loose)
F32 = NDArray[Any]  # float32 image


_NOISE_BANKS: dict[tuple[tuple[int, ...], float], tuple[U8, U8]] = {}
_MAX_BANKS = 4  # a clip set draws one sigma per clip; keep only the recent ones


def _noise_bank(shape: tuple[int, ...], sigma: float) -> tuple[U8, U8]:
    """Positive and negative parts (uint8) of a bank of Gaussian noise of ``sigma``.

    Drawing fresh noise per frame dominates rendering time, so a bank 64 px larger than
    the frame is drawn once (fixed seed) and a ``t``-dependent shifted crop is used. The
    noise is stored split into its positive and negative parts, as uint8, so adding it is
    two saturating OpenCV operations instead of an int16 round trip through numpy.
    """
    key = (tuple(shape), float(sigma))
    bank = _NOISE_BANKS.get(key)
    if bank is None:
        h, w = shape[:2]
        rng = np.random.default_rng(12345)
        unit = rng.standard_normal((h + 64, w + 64, *shape[2:])).astype(np.float32)
        noise = np.clip((unit * sigma).astype(np.int16), -255, 255)
        bank = (np.clip(noise, 0, 255).astype(np.uint8), np.clip(-noise, 0, 255).astype(np.uint8))
        if len(_NOISE_BANKS) >= _MAX_BANKS:
            _NOISE_BANKS.pop(next(iter(_NOISE_BANKS)))
        _NOISE_BANKS[key] = bank
    return bank


def add_noise(frame: U8, sigma: float, t: int = 0) -> U8:
    """``frame`` plus Gaussian noise of ``sigma`` grey levels for frame ``t`` (saturating)."""
    pos, neg = _noise_bank(frame.shape, sigma)
    h, w = frame.shape[:2]
    dy, dx = (t * 37) % 64, (t * 53 + t // 64) % 64
    out: U8 = cv2.subtract(
        cv2.add(frame, pos[dy : dy + h, dx : dx + w]), neg[dy : dy + h, dx : dx + w]
    )
    return out


class Effect:
    """Base: identity."""

    def apply(self, frame: U8, t: int) -> U8:
        return frame


@dataclass
class Flicker(Effect):
    """Indoor mains flicker aliased by the camera: a global gain oscillating a few Hz."""

    depth: float = 0.2
    freq: float = 7.0  # Hz, after aliasing against the frame rate
    fps: float = 30.0
    jitter: float = 0.05

    def apply(self, frame: U8, t: int) -> U8:
        rng = np.random.default_rng(t * 7919 + 13)
        g = 1.0 + self.depth * np.sin(2 * np.pi * self.freq * t / self.fps)
        g += self.jitter * rng.standard_normal()
        return cv2.convertScaleAbs(frame, alpha=float(g))


@dataclass
class Clouds(Effect):
    """Outdoor cloud shadows drifting across the scene (a smooth, moving gain field)."""

    rng: np.random.Generator
    width: int
    height: int
    depth: float = 0.45
    speed: float = 2.0  # px/frame at full resolution
    _field: F32 = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = self.rng.standard_normal((12, 24)).astype(np.float32)
        big = cv2.resize(n, (self.width * 2, self.height), interpolation=cv2.INTER_CUBIC)
        big = (big - big.min()) / max(float(big.max() - big.min()), 1e-6)
        self._field = (1.0 - self.depth * big).astype(np.float32)

    def apply(self, frame: U8, t: int) -> U8:
        off = int(self.speed * t) % self.width
        gain = np.ascontiguousarray(self._field[:, off : off + self.width])
        out: U8 = cv2.multiply(frame, cv2.merge([gain, gain, gain]), dtype=cv2.CV_8U)
        return out


@dataclass
class Sun(Effect):
    """Strong sun: over-exposure, lifted blacks and a desaturated, washed-out glove."""

    gain: float = 1.7
    offset: float = 40.0
    desat: float = 0.4

    def apply(self, frame: U8, t: int) -> U8:
        bright = cv2.convertScaleAbs(frame, alpha=self.gain, beta=self.offset)
        grey = cv2.cvtColor(cv2.cvtColor(bright, cv2.COLOR_BGR2GRAY), cv2.COLOR_GRAY2BGR)
        return cv2.addWeighted(bright, 1.0 - self.desat, grey, self.desat, 0.0)


@dataclass
class Dim(Effect):
    """A dim scene with a high sensor gain: dark image and heavy noise."""

    gain: float = 0.3
    sigma: float = 10.0  # grey levels of Gaussian noise after the gain

    def apply(self, frame: U8, t: int) -> U8:
        return add_noise(cv2.convertScaleAbs(frame, alpha=self.gain), self.sigma, t)


@dataclass
class WhiteBalance(Effect):
    """Auto-white-balance drift: per-channel gains that wander over time."""

    start: tuple[float, float, float] = (1.0, 1.0, 1.0)  # B, G, R gains
    end: tuple[float, float, float] = (0.7, 1.0, 1.3)
    period: float = 150.0  # frames for one full swing

    def apply(self, frame: U8, t: int) -> U8:
        w = 0.5 - 0.5 * np.cos(2 * np.pi * t / self.period)
        gains = [(1 - w) * a + w * b for a, b in zip(self.start, self.end, strict=True)]
        m = np.diag(np.asarray(gains, np.float32))
        return cv2.transform(frame, m)


@dataclass
class Noise(Effect):
    """Mild sensor noise (grey levels)."""

    sigma: float = 3.0

    def apply(self, frame: U8, t: int) -> U8:
        return add_noise(frame, self.sigma, t)


@dataclass
class Defocus(Effect):
    """Out-of-focus optics."""

    sigma: float = 1.5

    def apply(self, frame: U8, t: int) -> U8:
        return cv2.GaussianBlur(frame, (0, 0), self.sigma)


@dataclass
class Jpeg(Effect):
    """Heavy JPEG compression (blocking, chroma bleeding), as a cheap IP camera does."""

    quality: int = 25

    def apply(self, frame: U8, t: int) -> U8:
        ok, buf = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, self.quality])
        if not ok:
            return frame
        out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
        return out if out is not None else frame


def _pick_gains(rng: np.random.Generator) -> tuple[float, float, float]:
    warm = rng.uniform(0.0, 1.0)
    return (float(1.0 - 0.35 * warm), float(rng.uniform(0.9, 1.1)), float(1.0 + 0.35 * warm))


def make(name: str, rng: np.random.Generator, width: int, height: int, fps: float) -> Effect:
    """Build one named effect with random parameters."""
    if name == "flicker":
        return Flicker(rng.uniform(0.12, 0.3), rng.uniform(3.0, 12.0), fps, rng.uniform(0, 0.06))
    if name == "clouds":
        return Clouds(rng, width, height, rng.uniform(0.3, 0.6), rng.uniform(1.0, 4.0))
    if name == "sun":
        return Sun(rng.uniform(1.5, 2.0), rng.uniform(25, 60), rng.uniform(0.3, 0.55))
    if name == "dim":
        return Dim(rng.uniform(0.22, 0.4), rng.uniform(6.0, 13.0))
    if name == "white_balance":
        return WhiteBalance(_pick_gains(rng), _pick_gains(rng)[::-1], rng.uniform(90, 240))
    if name == "noise":
        return Noise(rng.uniform(1.5, 5.0))
    if name == "defocus":
        return Defocus(rng.uniform(0.8, 2.0))
    if name == "jpeg":
        return Jpeg(int(rng.integers(12, 35)))
    raise ValueError(f"unknown effect {name!r}")
