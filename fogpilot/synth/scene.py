"""One synthetic scene: background, pilot's arm and glove, distractors, lighting, codec.

A scene is fully determined by ``(condition, seed)``; iterating it yields an endless
stream of ``(BGR uint8 frame, label)``. Conditions are the cases of issue 3, item 1:

======================  ==============================================================
clean                   photo/procedural background, mild sensor noise
still_distractors       blue book, flag, shirt in view
moving_distractors      blue person / car / bag passing, some across the glove
flicker                 indoor mains flicker
clouds                  cloud shadows drifting over the scene
sun                     over-exposure, washed-out desaturated glove
dim                     dark scene with heavy sensor noise
white_balance           auto-white-balance drift
jpeg                    heavy JPEG artefacts (on top of the MPEG-4 codec of the file)
small                   a small, far-away hand (22-38 px long)
fast                    0.25-0.35 s strokes with strong motion blur
leave                   the hand drops out of view and comes back elsewhere
mixed                   several of the above at once
sky                     blue sky behind the hand (the stretch case)
======================  ==============================================================
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from fogpilot.schemas.messages import Gesture
from fogpilot.synth import backgrounds, distractors, effects
from fogpilot.synth.glove import GloveStyle, composite, make_sprite
from fogpilot.synth.script import HandState, Motion, Script

U8 = NDArray[Any]  # BGR or grey uint8 image (cv2 typing is loose)

CONDITIONS: tuple[str, ...] = (
    "clean",
    "still_distractors",
    "moving_distractors",
    "flicker",
    "clouds",
    "sun",
    "dim",
    "white_balance",
    "jpeg",
    "small",
    "fast",
    "leave",
    "mixed",
    "sky",
)
STRETCH: frozenset[str] = frozenset({"sky"})
_LIGHTING = ("flicker", "clouds", "sun", "dim", "white_balance", "jpeg")
_BLOCK = 90  # frames of hand trajectory planned ahead (to aim moving distractors)


@dataclass(frozen=True)
class SceneSpec:
    """What to render. Sizes in px, rate in frames/s."""

    condition: str = "clean"
    seed: int = 0
    width: int = 640
    height: int = 480
    fps: float = 30.0


def _motion(cond: str, rng: np.random.Generator, scale: float) -> Motion:
    size = rng.uniform(22, 38) if cond == "small" else rng.uniform(60, 125)
    stroke = (0.25, 0.35) if cond == "fast" else (0.3, 0.8)
    return Motion(
        size=float(size * scale),
        stroke_s=stroke,
        hold_s=(0.5, 1.3),
        tremble=float(rng.uniform(0.005, 0.02)),
        leave_every=int(rng.integers(2, 4)) if cond in ("leave", "mixed") else 0,
    )


def _effect_names(cond: str, rng: np.random.Generator) -> list[str]:
    names: list[str] = []
    if cond in _LIGHTING:
        names.append(cond)
    if cond == "mixed":
        names += [str(n) for n in rng.choice(_LIGHTING[:-1], 2, replace=False)]
        # dim and sun together make no sense; keep the first one
        if "dim" in names and "sun" in names:
            names.remove("sun")
    if "dim" not in names:
        names.append("noise")
    if rng.random() < 0.3 and cond != "fast":
        names.append("defocus")
    if cond == "mixed" and rng.random() < 0.5:
        names.append("jpeg")
    order = {n: i for i, n in enumerate((*_LIGHTING[:-1], "noise", "defocus", "jpeg"))}
    return sorted(set(names), key=order.__getitem__)


class Scene:
    """Endless renderer of one ``SceneSpec``; iterate for ``(frame, label)``."""

    def __init__(self, spec: SceneSpec) -> None:
        if spec.condition not in CONDITIONS:
            raise ValueError(f"unknown condition {spec.condition!r}; one of {CONDITIONS}")
        self.spec = spec
        rng = np.random.default_rng([spec.seed, CONDITIONS.index(spec.condition)])
        self.rng = rng
        w, h, cond = spec.width, spec.height, spec.condition
        scale = min(w / 640.0, h / 480.0)
        self.background_name, bg = backgrounds.pick(rng, w, h, sky=cond == "sky")
        self.style = GloveStyle(
            hue=float(rng.uniform(104, 122)),
            sat=float(rng.uniform(150, 245)),
            val=float(rng.uniform(130, 220)),
            spread=float(rng.uniform(0.7, 1.3)),
        )
        self.motion = _motion(cond, rng, scale)
        n_still = int(rng.integers(1, 4)) if cond in ("still_distractors", "mixed") else 0
        self.still = [
            distractors.paint_still(bg, rng, self.style.hue, self.motion.size)
            for _ in range(n_still)
        ]
        self.background = bg
        self.movers_per_block = 1 if cond in ("moving_distractors", "mixed") else 0
        self.effects = [effects.make(n, rng, w, h, spec.fps) for n in _effect_names(cond, rng)]
        self.exposure = float(rng.uniform(0.7, 1.0) if cond == "fast" else rng.uniform(0.3, 0.8))
        self.sprite = make_sprite(self.motion.size, self.style, rng)
        self.sleeve = tuple(float(c) for c in backgrounds._warm(rng, 40, 200))
        self.shoulder = (float(rng.uniform(0.2, 0.8) * w), float(h + 1.5 * self.motion.size))

    def _arm(self, img: U8, s: HandState) -> None:
        a = np.deg2rad(s.angle)
        wrist = (s.x + np.sin(a) * 0.35 * s.size, s.y + np.cos(a) * 0.35 * s.size)
        cv2.line(
            img,
            (int(wrist[0]), int(wrist[1])),
            (int(self.shoulder[0]), int(self.shoulder[1])),
            self.sleeve,
            max(2, int(0.3 * s.size)),
            cv2.LINE_AA,
        )

    def _plan(
        self, script: Iterator[HandState], t0: int
    ) -> tuple[list[HandState], list[distractors.Mover]]:
        states = [next(script) for _ in range(_BLOCK)]
        movers = []
        for _ in range(self.movers_per_block):
            k = int(self.rng.integers(0, _BLOCK))
            aim = (states[k].x, states[k].y) if self.rng.random() < 0.7 else None
            movers.append(
                distractors.make_mover(
                    self.rng,
                    self.style.hue,
                    self.motion.size,
                    self.spec.width,
                    self.spec.height,
                    self.spec.fps,
                    t0 + k,
                    aim,
                )
            )
        return states, movers

    def _render(self, s: HandState, prev: HandState, movers: list[distractors.Mover], t: int) -> U8:
        img = self.background.copy()
        for m in movers:
            m.draw(img, t)
        if -s.size < s.x < self.spec.width + s.size and -s.size < s.y < self.spec.height + s.size:
            self._arm(img, s)
            dx, dy = s.x - prev.x, s.y - prev.y
            jump = abs(dx) + abs(dy) > s.size  # re-entry elsewhere: no smear
            blur = (0.0, 0.0) if jump else (dx * self.exposure, dy * self.exposure)
            composite(img, self.sprite, s.x, s.y, s.angle, blur)
        for e in self.effects:
            img = e.apply(img, t)
        return img

    def __iter__(self) -> Iterator[tuple[U8, Gesture]]:
        script = iter(
            Script(self.rng, self.motion, self.spec.width, self.spec.height, self.spec.fps)
        )
        t = 0
        movers: list[distractors.Mover] = []
        prev: HandState | None = None
        while True:
            states, new = self._plan(script, t)
            # movers live for ~10 s of frames, then are forgotten
            movers = [m for m in movers if t - m.start < 10 * self.spec.fps] + new
            for s in states:
                yield self._render(s, prev or s, movers, t), s.label
                prev = s
                t += 1


def render(spec: SceneSpec, n_frames: int) -> Iterator[tuple[U8, Gesture]]:
    """The first ``n_frames`` frames of a scene."""
    for i, item in enumerate(Scene(spec)):
        if i >= n_frames:
            return
        yield item
