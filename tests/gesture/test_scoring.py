"""Eval scoring on hand-made label/prediction cases."""

from __future__ import annotations

import pytest

from fogpilot.services.gesture.scoring import Stroke, score_clip, strokes

N, U, L = "none", "up", "left"


def test_strokes_are_maximal_runs_of_one_label() -> None:
    assert strokes([N, U, U, N, L, L, U, N]) == [Stroke(1, 2, U), Stroke(4, 5, L), Stroke(6, 6, U)]
    assert strokes([N, N]) == []


def test_perfect_prediction() -> None:
    labels = [N] * 5 + [U] * 6 + [N] * 10
    command = [""] * 21
    command[7] = U
    s = score_clip(labels, labels, command, fps=30.0).summary()
    assert s["raw_accuracy"] == 1.0
    assert s["command_accuracy"] == 1.0 and s["false_commands"] == 0
    assert s["stroke_recall"] == 1.0
    assert s["latency_median_ms"] == pytest.approx(2 / 30 * 1000)


def test_wrong_and_late_commands() -> None:
    labels = [N] * 5 + [U] * 5 + [N] * 40
    command = [""] * 50
    command[2] = L  # no stroke at all: false
    command[12] = U  # 3 frames after the stroke: inside the 0.5 s grace, right
    command[40] = U  # 31 frames after: false
    s = score_clip(labels, labels, command, fps=30.0).summary()
    assert s["emissions"] == 3 and s["false_commands"] == 2
    assert s["command_accuracy"] == pytest.approx(1 / 3)
    assert s["stroke_recall"] == 1.0


def test_missed_stroke_and_none_commands_do_not_count_as_emissions() -> None:
    labels = [N] * 3 + [L] * 4 + [N] * 3
    raw = [N] * 10
    s = score_clip(labels, raw, ["none"] * 10).summary()
    assert s["emissions"] == 0 and s["command_accuracy"] == 1.0
    assert s["stroke_recall"] == 0.0 and s["latency_median_ms"] is None
    assert s["raw_accuracy"] == pytest.approx(0.6)
    assert s["confusion"]["rows_label_cols_raw"]["left"]["none"] == 4
