"""ProcessGroup: children with their own logs, and a lowered priority when asked."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from fogpilot.core.processes import ProcessGroup

PRINT_NICENESS = [sys.executable, "-c", "import os; print(os.nice(0))"]


def _niceness_of_child(tmp_path: Path, nice: int) -> int:
    group = ProcessGroup(tmp_path)
    child = group.start(f"child{nice}", [], argv=PRINT_NICENESS, nice=nice)
    assert child.popen is not None
    assert child.popen.wait(timeout=30) == 0
    group.stop_all()
    return int(child.log_path.read_text().strip())


def test_a_child_started_with_nice_runs_at_a_lower_priority(tmp_path: Path) -> None:
    own = os.nice(0)
    assert _niceness_of_child(tmp_path, 0) == own
    assert _niceness_of_child(tmp_path, 3) == min(own + 3, 19)
    assert os.nice(0) == own  # the parent's priority is untouched
