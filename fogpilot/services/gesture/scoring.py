"""Scoring of gesture predictions against ``frame,label`` ground truth.

Definitions (frames at the clip's fps):

* **raw accuracy**: fraction of frames whose ``raw`` equals the label.
* **stroke**: a maximal run of one non-``none`` label, ``[start, end]``.
* **emission**: a frame whose ``command`` is a direction (changes and heartbeats alike;
  ``none`` commands and empty cells are not emissions).
* an emission of direction D at frame t is **right** when a stroke of D has
  ``start <= t <= end + grace``; otherwise it is a **false command**.
  **command accuracy** = right emissions / all emissions (1.0 when there are none).
* a stroke is **recalled** when an emission of its direction falls in
  ``[start, end + grace]``; **latency** = (first such frame - start) / fps, in ms.
* ``grace`` defaults to 0.5 s: the tail of a command just after the hand stopped.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from fogpilot.schemas.messages import GESTURES

GRACE_S = 0.5


@dataclass(frozen=True)
class Stroke:
    start: int
    end: int
    label: str


def strokes(labels: Sequence[str]) -> list[Stroke]:
    """Maximal runs of one non-none label."""
    out: list[Stroke] = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            if labels[start] != "none":
                out.append(Stroke(start, i - 1, labels[start]))
            start = i
    return out


@dataclass
class Score:
    """Counts of one clip or of a pooled set; ratios are derived properties."""

    frames: int = 0
    raw_correct: int = 0
    emissions: int = 0
    false_commands: int = 0
    strokes: int = 0
    recalled: int = 0
    latencies_ms: list[float] = field(default_factory=list)
    confusion: dict[str, dict[str, int]] = field(
        default_factory=lambda: {a: dict.fromkeys(GESTURES, 0) for a in GESTURES}
    )

    def add(self, other: Score) -> None:
        for name in ("frames", "raw_correct", "emissions", "false_commands", "strokes", "recalled"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.latencies_ms += other.latencies_ms
        for a in GESTURES:
            for b in GESTURES:
                self.confusion[a][b] += other.confusion[a][b]

    def summary(self) -> dict[str, Any]:
        """Ratios (0..1) and the median latency (ms, None without a recalled stroke)."""
        right = self.emissions - self.false_commands
        return {
            "frames": self.frames,
            "raw_accuracy": self.raw_correct / self.frames if self.frames else 0.0,
            "command_accuracy": right / self.emissions if self.emissions else 1.0,
            "emissions": self.emissions,
            "false_commands": self.false_commands,
            "strokes": self.strokes,
            "stroke_recall": self.recalled / self.strokes if self.strokes else 1.0,
            "latency_median_ms": statistics.median(self.latencies_ms)
            if self.latencies_ms
            else None,
            "confusion": {"rows_label_cols_raw": asdict(self)["confusion"]},
        }


def score_clip(
    labels: Sequence[str],
    raw: Sequence[str],
    command: Sequence[str],
    fps: float = 30.0,
    grace_s: float = GRACE_S,
) -> Score:
    """Score one clip; the three sequences are aligned by frame (shorter ones padded)."""
    n = len(labels)
    raw = list(raw[:n]) + ["none"] * max(0, n - len(raw))
    command = list(command[:n]) + [""] * max(0, n - len(command))
    grace = int(round(grace_s * fps))
    sc = Score(frames=n)
    for lab, r in zip(labels, raw, strict=True):
        sc.raw_correct += lab == r
        if lab in sc.confusion and r in sc.confusion[lab]:
            sc.confusion[lab][r] += 1
    found = strokes(labels)
    sc.strokes = len(found)
    for t, c in enumerate(command):
        if c in ("", "none"):
            continue
        sc.emissions += 1
        if not any(s.label == c and s.start <= t <= s.end + grace for s in found):
            sc.false_commands += 1
    for s in found:
        hits = [t for t in range(s.start, min(s.end + grace + 1, n)) if command[t] == s.label]
        if hits:
            sc.recalled += 1
            sc.latencies_ms.append((hits[0] - s.start) / fps * 1000.0)
    return sc
