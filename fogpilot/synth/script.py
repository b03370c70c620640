"""The pilot's gesture script: holds, strokes in the four directions, leaving the view.

Ground truth (the contract of every labels CSV written by the generator):

* the label of frame ``t`` is the direction the glove moved between frames ``t-1`` and
  ``t`` in image coordinates (left = toward x = 0, up = toward y = 0);
* a frame is labelled with a stroke's direction when, inside that stroke, the glove's
  speed is at least ``LABEL_SPEED_FRACTION`` of the stroke's peak speed and the glove
  centre is inside the image; the slow start and end of a stroke, holds, trembling,
  slow drift and frames with the glove out of view are ``none``;
* a stroke is a minimum-jerk progress ``s(tau)`` along its axis plus a small off-axis bow
  ``lateral * amplitude * sin(pi * s)``, so both components start and stop together and
  the along-axis motion always dominates (off-axis/along speed <= pi * lateral ~ 0.19).
  (Until round 2 the bow ran in linear time, so every stroke began and ended with the
  glove sliding sideways at full bow speed while the label was still ``none``.)
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from fogpilot.schemas.messages import Gesture

LABEL_SPEED_FRACTION = 0.3
DIRECTIONS: tuple[Gesture, ...] = ("up", "down", "left", "right")
_UNIT: dict[Gesture, tuple[float, float]] = {
    "up": (0.0, -1.0),
    "down": (0.0, 1.0),
    "left": (-1.0, 0.0),
    "right": (1.0, 0.0),
}


@dataclass(frozen=True)
class Motion:
    """How the pilot moves. Durations in s, sizes in px (hand length), speeds in px/s."""

    size: float = 90.0
    stroke_s: tuple[float, float] = (0.35, 0.8)
    hold_s: tuple[float, float] = (0.6, 1.4)
    amplitude: tuple[float, float] = (1.8, 3.2)  # in hand lengths
    tremble: float = 0.015  # amplitude, fraction of hand length
    leave_every: int = 0  # leave the view after this many strokes (0: never)
    lateral: float = 0.06  # off-axis wobble of a stroke, fraction of its amplitude


@dataclass(frozen=True)
class HandState:
    """Glove pose in one frame: centre (px), size (px), roll (deg), motion blur (px)."""

    x: float
    y: float
    size: float
    angle: float
    visible: bool
    label: Gesture


def _min_jerk(tau: np.ndarray) -> np.ndarray:
    return np.asarray(10 * tau**3 - 15 * tau**4 + 6 * tau**5)


class Script:
    """Endless, deterministic hand trajectory for one clip (``next()`` per frame)."""

    def __init__(
        self, rng: np.random.Generator, motion: Motion, width: int, height: int, fps: float
    ) -> None:
        self.rng, self.m, self.w, self.h, self.fps = rng, motion, width, height, fps
        self.margin = 0.6 * motion.size + 8
        self.x = rng.uniform(self.margin, width - self.margin)
        self.y = rng.uniform(self.margin, height - self.margin)
        self.t = 0
        self.n_strokes = 0
        self.queue: list[Gesture] = []
        self.phase = rng.uniform(0, 2 * np.pi, 4)
        self.freq = rng.uniform(4.0, 10.0, 2)  # Hz, physiological tremor band

    def _room(self, d: Gesture) -> float:
        ux, uy = _UNIT[d]
        if ux < 0:
            return self.x - self.margin
        if ux > 0:
            return self.w - self.margin - self.x
        if uy < 0:
            return self.y - self.margin
        return self.h - self.margin - self.y

    def _widest(self) -> Gesture:
        rooms = [self._room(d) for d in DIRECTIONS]
        return DIRECTIONS[int(np.argmax(rooms))]

    def _next_direction(self, amp: float) -> Gesture | None:
        if not self.queue:
            self.queue = [DIRECTIONS[i] for i in self.rng.permutation(4)]
        for d in list(self.queue):
            if self._room(d) >= amp:
                self.queue.remove(d)
                return d
        best = self._widest()
        return best if self._room(best) >= 0.5 * amp else None

    def _tremble(self, size: float) -> tuple[float, float]:
        t = self.t / self.fps
        a = self.m.tremble * size
        dx = a * np.sin(2 * np.pi * self.freq[0] * t + self.phase[0])
        dy = a * np.sin(2 * np.pi * self.freq[1] * t + self.phase[1])
        return float(dx), float(dy)

    def _state(self, x: float, y: float, label: Gesture) -> HandState:
        inside = 0 <= x < self.w and 0 <= y < self.h
        angle = 6.0 * np.sin(0.7 * self.t / self.fps + self.phase[2])
        return HandState(x, y, self.m.size, float(angle), inside, label if inside else "none")

    def hold(self) -> Iterator[HandState]:
        n = int(self.rng.uniform(*self.m.hold_s) * self.fps)
        drift = self.rng.normal(0, 0.05 * self.m.size / self.fps, 2)  # px/frame, slow
        for _ in range(max(n, 1)):
            self.x = float(np.clip(self.x + drift[0], self.margin, self.w - self.margin))
            self.y = float(np.clip(self.y + drift[1], self.margin, self.h - self.margin))
            dx, dy = self._tremble(self.m.size)
            self.t += 1
            yield self._state(self.x + dx, self.y + dy, "none")

    def stroke(self, d: Gesture, amp: float) -> Iterator[HandState]:
        n = max(4, int(round(self.rng.uniform(*self.m.stroke_s) * self.fps)))
        ux, uy = _UNIT[d]
        s = _min_jerk(np.linspace(0.0, 1.0, n + 1))
        speed = np.diff(s)
        fast = speed >= LABEL_SPEED_FRACTION * speed.max()
        # The off-axis bow follows the stroke's own progress ``s``: a real hand does not
        # slide sideways at full speed while its stroke has not started yet (a bow in
        # linear time did exactly that, and the first frames of every stroke moved
        # perpendicular to the labelled direction).
        wob = self.m.lateral * amp * np.sin(np.pi * s) * self.rng.choice([-1.0, 1.0])
        x0, y0 = self.x, self.y
        for i in range(1, n + 1):
            self.x = x0 + ux * amp * s[i] + uy * wob[i]
            self.y = y0 + uy * amp * s[i] + ux * wob[i]
            dx, dy = self._tremble(self.m.size)
            self.t += 1
            yield self._state(self.x + dx, self.y + dy, d if fast[i - 1] else "none")

    def leave(self) -> Iterator[HandState]:
        """Drop the hand out of view, wait, raise it back in at another place."""
        yield from self.stroke("down", self.h - self.y + self.m.size)
        gone = int(self.rng.uniform(0.5, 1.5) * self.fps)
        for _ in range(gone):
            self.t += 1
            yield HandState(self.x, self.y, self.m.size, 0.0, False, "none")
        self.x = self.rng.uniform(self.margin, self.w - self.margin)
        target = self.rng.uniform(self.margin, self.h - self.margin)
        self.y = self.h + self.m.size
        yield from self.stroke("up", self.y - target)

    def __iter__(self) -> Iterator[HandState]:
        while True:
            yield from self.hold()
            if self.m.leave_every and self.n_strokes and self.n_strokes % self.m.leave_every == 0:
                self.n_strokes += 1
                yield from self.leave()
                continue
            amp = max(self.rng.uniform(*self.m.amplitude) * self.m.size, 0.12 * min(self.w, self.h))
            nd = self._next_direction(amp)
            d: Gesture = nd if nd is not None else self._widest()  # cornered
            amp = min(amp, self._room(d))
            self.n_strokes += 1
            yield from self.stroke(d, amp)
