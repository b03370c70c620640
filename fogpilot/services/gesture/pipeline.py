"""Detector + debouncer for one camera: the single code path of the live service and of
the offline ``detect`` tool (same defaults, causal, no look-ahead)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from fogpilot.services.gesture.colour import GloveConfig
from fogpilot.services.gesture.debounce import DebounceConfig, Debouncer, PaperDebouncer
from fogpilot.services.gesture.detector import RobustDetector
from fogpilot.services.gesture.paper import PaperDetector
from fogpilot.services.gesture.types import Debouncer as DebouncerProto
from fogpilot.services.gesture.types import Detector, FrameResult, Image, Publish

Mode = Literal["robust", "paper"]
MODES: tuple[Mode, ...] = ("robust", "paper")


@dataclass(frozen=True)
class Step:
    """Outcome of one frame: the detection and, when due, the command to publish."""

    result: FrameResult
    publish: Publish | None


class GesturePipeline:
    """``step(frame, t_s)`` per frame; ``t_s`` is the capture time in s (any origin)."""

    def __init__(
        self,
        mode: Mode = "robust",
        glove: GloveConfig | None = None,
        debounce: DebounceConfig | None = None,
    ) -> None:
        self.mode = mode
        self.detector: Detector
        self.debouncer: DebouncerProto
        if mode == "paper":
            self.detector, self.debouncer = PaperDetector(), PaperDebouncer()
        elif mode == "robust":
            self.detector, self.debouncer = RobustDetector(glove), Debouncer(debounce)
        else:
            raise ValueError(f"unknown mode {mode!r}; one of {MODES}")

    def reduction(self, width: int) -> int:
        """Factor (1 or 2) by which a frame ``width`` px wide may be decoded reduced: 2
        when the detector analyses at half the width or less anyway."""
        work = getattr(self.detector, "work_width", None)
        return 2 if isinstance(work, int) and 2 * work <= width else 1

    def step(self, frame: Image, t_s: float, scale: float = 1.0) -> Step:
        """``scale``: full-resolution px per ``frame`` px (a reduced decode: 2); the
        result's coordinates are in full-resolution px either way."""
        result = self.detector.process(frame, scale)
        return Step(result, self.debouncer.update(result, t_s))
