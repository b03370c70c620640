"""Other blue things: still ones painted into the background, moving ones per frame.

Still: a book, a flag, a shirt on a chair. Moving: a person in a blue shirt walking past,
a blue car, a blue bag swung across the view. Moving ones can be aimed so they pass
close to or across the glove. Their blue is drawn near the glove's hue on purpose.
Sizes are px at the clip's resolution.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from fogpilot.synth.glove import hsv_to_bgr

U8 = NDArray[Any]  # BGR or grey uint8 image (cv2 typing is loose)


def blue(rng: np.random.Generator, hue: float) -> tuple[float, float, float]:
    """A BGR blue near ``hue`` (OpenCV units) with random saturation and value."""
    return hsv_to_bgr(
        float(np.clip(hue + rng.normal(0, 6), 95, 130)), rng.uniform(110, 250), rng.uniform(90, 230)
    )


def _shade(color: tuple[float, float, float], k: float) -> tuple[float, float, float]:
    return (color[0] * k, color[1] * k, color[2] * k)


def paint_still(img: U8, rng: np.random.Generator, hue: float, hand: float) -> str:
    """Paint one still blue object into ``img`` (in place); returns its kind."""
    h, w = img.shape[:2]
    kind = str(rng.choice(["book", "flag", "shirt"]))
    c = blue(rng, hue)
    x, y = rng.uniform(0.05 * w, 0.85 * w), rng.uniform(0.05 * h, 0.85 * h)
    if kind == "book":
        bw, bh = hand * rng.uniform(0.6, 1.4), hand * rng.uniform(0.8, 1.8)
        box = ((x, y), (bw, bh), rng.uniform(-30, 30))
        pts = cv2.boxPoints(box).astype(np.int32)
        cv2.fillPoly(img, [pts], c, cv2.LINE_AA)
        cv2.polylines(img, [pts], True, _shade(c, 0.6), 2, cv2.LINE_AA)
    elif kind == "flag":
        fw, fh = hand * rng.uniform(1.0, 2.5), hand * rng.uniform(0.7, 1.5)
        cv2.rectangle(img, (int(x), int(y)), (int(x + fw), int(y + fh)), c, -1)
        for i in range(1, 4):
            yy = int(y + i * fh / 4)
            cv2.line(img, (int(x), yy), (int(x + fw), yy), (235, 235, 235), max(1, int(fh / 14)))
        cv2.line(img, (int(x), int(y)), (int(x), int(y + 3 * fh)), (60, 60, 70), 3)
    else:
        sw = hand * rng.uniform(1.4, 2.4)
        cv2.ellipse(img, (int(x), int(y)), (int(sw / 2), int(sw * 0.7)), 0, 0, 360, c, -1)
        cv2.rectangle(
            img,
            (int(x - sw * 0.8), int(y - sw * 0.5)),
            (int(x + sw * 0.8), int(y - sw * 0.25)),
            _shade(c, 0.85),
            -1,
        )
    return kind


@dataclass
class Mover:
    """A blue object moving on a straight line at constant speed (px/frame)."""

    kind: str
    color: tuple[float, float, float]
    x0: float
    y0: float
    vx: float
    vy: float
    size: float  # px, characteristic size
    start: int  # first frame it moves

    def draw(self, img: U8, t: int) -> None:
        k = t - self.start
        if k < 0:
            return
        x, y = self.x0 + self.vx * k, self.y0 + self.vy * k
        s = self.size
        if self.kind == "person":
            cv2.ellipse(
                img,
                (int(x), int(y)),
                (int(s * 0.35), int(s * 0.6)),
                0,
                0,
                360,
                self.color,
                -1,
                cv2.LINE_AA,
            )
            cv2.circle(img, (int(x), int(y - s * 0.85)), int(s * 0.2), (120, 150, 200), -1)
            cv2.rectangle(
                img,
                (int(x - s * 0.25), int(y + s * 0.5)),
                (int(x + s * 0.25), int(y + s * 1.6)),
                (50, 45, 40),
                -1,
            )
        elif self.kind == "car":
            cv2.rectangle(
                img,
                (int(x - s), int(y - s * 0.3)),
                (int(x + s), int(y + s * 0.3)),
                self.color,
                -1,
                cv2.LINE_AA,
            )
            cv2.rectangle(
                img,
                (int(x - s * 0.5), int(y - s * 0.6)),
                (int(x + s * 0.4), int(y - s * 0.3)),
                _shade(self.color, 0.8),
                -1,
            )
            for wx in (-0.6, 0.6):
                cv2.circle(img, (int(x + wx * s), int(y + s * 0.3)), int(s * 0.2), (20, 20, 20), -1)
        else:  # bag
            cv2.ellipse(
                img,
                (int(x), int(y)),
                (int(s * 0.6), int(s * 0.45)),
                20,
                0,
                360,
                self.color,
                -1,
                cv2.LINE_AA,
            )


def make_mover(
    rng: np.random.Generator,
    hue: float,
    hand: float,
    width: int,
    height: int,
    fps: float,
    start: int,
    aim: tuple[float, float] | None,
) -> Mover:
    """A mover entering from a side; with ``aim`` it passes through that point (px)."""
    kind = str(rng.choice(["person", "car", "bag"]))
    size = (
        hand
        * {
            "person": rng.uniform(1.6, 2.6),
            "car": rng.uniform(1.8, 3.0),
            "bag": rng.uniform(1.3, 2.0),
        }[kind]
    )
    speed = rng.uniform(0.15, 0.5) * width / fps  # crosses the frame in 2..7 s
    left_to_right = bool(rng.random() < 0.5)
    x0 = -size * 1.2 if left_to_right else width + size * 1.2
    vx = speed if left_to_right else -speed
    if aim is not None:
        # Reach the aim point after it has walked in part-way; offset a little so some
        # pass just beside the glove and some straight across it.
        y0 = aim[1] + rng.uniform(-0.6, 0.6) * hand
        start = max(0, start - int(abs(aim[0] - x0) / speed))
    else:
        y0 = rng.uniform(0.2, 0.8) * height
    vy = rng.uniform(-0.1, 0.1) * speed if kind == "bag" else 0.0
    return Mover(kind, blue(rng, hue), x0, y0, vx, vy, size, start)
