"""Plain result types shared by the detectors, the debouncers and the tools."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from numpy.typing import NDArray

from fogpilot.schemas.messages import Gesture

Image = NDArray[Any]  # cv2 images: BGR/grey uint8 (cv2's own typing is loose)


@dataclass(frozen=True)
class FrameResult:
    """What a detector saw in one frame. Coordinates are full-frame px, x right, y down."""

    found: bool = False
    x: float = -1.0  # px, glove centre
    y: float = -1.0  # px
    area: float = 0.0  # px^2 at full resolution
    raw: Gesture = "none"  # per-frame direction of motion
    score: float = 0.0  # 0..1, confidence that the glove was found
    ambiguous: bool = False  # glove merged with/near a distractor: no new command onsets
    mask: Image | None = field(default=None, compare=False, repr=False)  # analysis-res mask
    scale: float = 1.0  # full-res px per analysis px (for drawing the mask)


@dataclass(frozen=True)
class Publish:
    """A GestureCommand the service publishes now."""

    gesture: Gesture
    heartbeat: bool
    confidence: float = 1.0


class Detector(Protocol):
    """Per-frame glove detector; causal, keeps its own state between frames."""

    def process(self, frame: Image, scale: float = 1.0) -> FrameResult:
        """``scale``: full-resolution px per ``frame`` px; results are full-resolution."""
        ...

    def reset(self) -> None: ...


class Debouncer(Protocol):
    """Raw per-frame labels -> commands; ``t_s`` is the frame's time in s (any origin)."""

    def update(self, result: FrameResult, t_s: float) -> Publish | None: ...


def in_band(area: float, ref: float, band: tuple[float, float]) -> bool:
    """Whether ``area`` lies within ``band`` (low, high fractions) of ``ref``: the size
    test of the identity rules (a hand the remembered hand's size)."""
    lo, hi = band
    return lo * ref <= area <= hi * ref
