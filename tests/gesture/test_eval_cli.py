"""``fogpilot eval gestures``: the parallel run gives the one-process report, bad input exits 2."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from fogpilot.services.gesture.evaluate import evaluate


def _eval_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fogpilot", "eval", "gestures", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_jobs_two_reports_what_one_process_reports(held_out_clips: Path, tmp_path: Path) -> None:
    clips = tmp_path / "clips"
    clips.mkdir()
    shutil.copy(held_out_clips / "manifest.json", clips)
    for stem in ("clip_001", "clip_002", "clip_003"):  # still, moving distractors, dim
        for ext in (".mp4", ".csv"):
            shutil.copy(held_out_clips / f"{stem}{ext}", clips)
    out = tmp_path / "rep.json"
    proc = _eval_cli(str(clips), "--jobs", "2", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    parallel = json.loads(out.read_text())
    serial = evaluate(clips, progress=False, jobs=1)
    assert [c["clip"] for c in parallel["clips"]] == ["clip_001", "clip_002", "clip_003"]
    assert parallel == json.loads(json.dumps(serial))
    assert "POOLED" in proc.stdout


def test_bad_jobs_and_missing_dir_exit_2(tmp_path: Path, held_out_clips: Path) -> None:
    zero = _eval_cli(str(held_out_clips), "--jobs", "0")
    assert zero.returncode == 2 and "--jobs" in zero.stderr
    missing = _eval_cli(str(tmp_path / "nowhere"))
    assert missing.returncode == 2 and "not a directory" in missing.stderr
