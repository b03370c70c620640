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

    def step(self, frame: Image, t_s: float) -> Step:
        result = self.detector.process(frame)
        return Step(result, self.debouncer.update(result, t_s))
