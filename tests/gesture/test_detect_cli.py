"""CSV contract of ``fogpilot gesture detect``, run as a real subprocess on a real file."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

from fogpilot.schemas.messages import GESTURES


def test_detect_writes_frame_raw_command_for_every_frame(
    held_out_clips: Path, tmp_path: Path
) -> None:
    video = held_out_clips / "clip_000.mp4"
    out = tmp_path / "pred.csv"
    ann = tmp_path / "ann.mp4"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "fogpilot",
            "gesture",
            "detect",
            "--video",
            str(video),
            "--out",
            str(out),
            "--annotate",
            str(ann),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    with out.open() as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = list(reader)
    with video.with_suffix(".csv").open() as fh:
        n_labels = sum(1 for _ in fh) - 1
    assert header == ["frame", "raw", "command"]
    assert [int(r[0]) for r in rows] == list(range(n_labels))
    assert {r[1] for r in rows} <= set(GESTURES)
    assert {r[2] for r in rows} <= set(GESTURES) | {""}
    assert rows[0][2] == "none"  # the service announces itself on the first frame
    commands = [i for i, r in enumerate(rows) if r[2]]
    assert max(b - a for a, b in zip(commands, commands[1:], strict=False)) <= 10  # >= 3 Hz
    assert ann.stat().st_size > 0
