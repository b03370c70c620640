"""Shared fixtures: a small held-out clip set, generated once per session.

Held-out policy: the detector was tuned on synth seeds 0-99; these clips use seed 2000.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from fogpilot.synth.clips import write_set

HELD_OUT_SEED = 2000
CONDITIONS = ("clean", "still_distractors", "moving_distractors", "dim", "fast", "small")


@pytest.fixture(scope="session")
def held_out_clips(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("held_out")
    write_set(out, HELD_OUT_SEED, len(CONDITIONS), seconds=6.0, conditions=CONDITIONS)
    return out
