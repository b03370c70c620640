"""Held-out accuracy: the default mode beats the paper mode and clears sane floors.

The clips (seed 2000) were never used for tuning. Floors are deliberately below the
issue's targets: this test guards against regressions, the eval report states figures.
"""

from __future__ import annotations

from pathlib import Path

from fogpilot.services.gesture.evaluate import evaluate


def test_default_mode_beats_paper_mode_on_held_out_clips(held_out_clips: Path) -> None:
    robust = evaluate(held_out_clips, "robust", progress=False)["pooled"]
    paper = evaluate(held_out_clips, "paper", progress=False)["pooled"]
    assert robust["raw_accuracy"] > paper["raw_accuracy"]
    assert robust["command_accuracy"] > paper["command_accuracy"]
    assert robust["stroke_recall"] > paper["stroke_recall"]
    # measured 0.96 (0.92 before f557940/83335de: re-arm, dim motion threshold; 0.90
    # before a91998b)
    assert robust["raw_accuracy"] >= 0.88
    assert robust["command_accuracy"] >= 0.9  # measured 1.0
    # measured 0.77 (17/22; 0.73 before f557940/83335de, 0.64 before the hand size was
    # taught only by strokes; the 'fast' clip's hand rests at the start and becomes
    # background, see the detector's known limitation)
    assert robust["stroke_recall"] >= 0.68
    assert (
        robust["latency_median_ms"] is not None and robust["latency_median_ms"] <= 150
    )  # measured 67
