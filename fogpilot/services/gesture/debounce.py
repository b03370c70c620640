"""Raw per-frame labels -> GestureCommand values.

Default (:class:`Debouncer`): a direction becomes the command after ``confirm``
consecutive frames of it (not while the detector flags the glove ``ambiguous``); the
command falls back to ``none`` after ``release`` frames without it (hysteresis: one
stray frame neither starts nor ends a command). It publishes on every change and repeats
the current value as a heartbeat every ``1 / heartbeat_hz`` s.

Paper (:class:`PaperDebouncer`): every ``window`` frames (10 at 30 fps = 3 Hz) the mode
of the last ``window`` raw labels is published; ties go to ``none``.

Both take time as an argument (s, any origin) and never read the clock.
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass

from fogpilot.schemas.messages import Gesture
from fogpilot.services.gesture.types import FrameResult, Publish


@dataclass(frozen=True)
class DebounceConfig:
    """Counts are frames, rates Hz."""

    confirm: int = 3
    release: int = 3
    heartbeat_hz: float = 5.0


class Debouncer:
    """Confirm-on-N, release-on-M debouncer with a heartbeat."""

    def __init__(self, cfg: DebounceConfig | None = None) -> None:
        self.cfg = cfg or DebounceConfig()
        if self.cfg.confirm < 1 or self.cfg.release < 1 or self.cfg.heartbeat_hz < 3.0:
            raise ValueError("confirm/release must be >= 1 frame, heartbeat >= 3 Hz")
        self.current: Gesture = "none"
        self.candidate: Gesture = "none"
        self.count = 0
        self.absent = 0
        self.last_publish: float | None = None

    def _publish(self, t_s: float, heartbeat: bool) -> Publish:
        self.last_publish = t_s
        return Publish(self.current, heartbeat)

    def update(self, result: FrameResult, t_s: float) -> Publish | None:
        raw = result.raw
        changed = False
        if raw != "none" and raw != self.current and not result.ambiguous:
            self.count = self.count + 1 if raw == self.candidate else 1
            self.candidate = raw
        else:
            self.candidate, self.count = "none", 0
        self.absent = 0 if raw == self.current else self.absent + 1
        if self.candidate != "none" and self.count >= self.cfg.confirm:
            self.current, changed = self.candidate, True
            self.candidate, self.count, self.absent = "none", 0, 0
        elif self.current != "none" and self.absent >= self.cfg.release:
            self.current, changed, self.absent = "none", True, 0
        if changed or self.last_publish is None:
            return self._publish(t_s, heartbeat=False)
        if t_s - self.last_publish >= 1.0 / self.cfg.heartbeat_hz - 1e-9:
            return self._publish(t_s, heartbeat=True)
        return None


class PaperDebouncer:
    """The paper's mode of ``window`` frames, published once per window."""

    def __init__(self, window: int = 10) -> None:
        self.window = window
        self.labels: deque[Gesture] = deque(maxlen=window)
        self.last: Gesture | None = None
        self.n = 0

    def update(self, result: FrameResult, t_s: float) -> Publish | None:
        self.labels.append(result.raw)
        self.n += 1
        if self.n % self.window:
            return None
        ranked = Counter(self.labels).most_common()
        mode: Gesture = ranked[0][0]
        if len(ranked) > 1 and ranked[1][1] == ranked[0][1]:
            mode = "none"
        heartbeat = mode == self.last
        self.last = mode
        return Publish(mode, heartbeat)
