"""ProcessGroup: children with their own logs, a lowered or a real-time priority when asked."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from fogpilot.core.processes import (
    REALTIME_PRIORITY,
    ProcessGroup,
    realtime_priority,
    realtime_thread,
)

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


REPORT_POLICY = [
    sys.executable,
    "-c",
    "import os, time; print('policy', os.sched_getscheduler(0), flush=True); time.sleep(60)",
]


def _may_use_realtime() -> bool:
    """Whether this process could put a child under SCHED_RR (root with CAP_SYS_NICE,
    or an RLIMIT_RTPRIO): tried on a throwaway child, never on the test process."""
    code = (
        "import os\n"
        "try:\n"
        "    os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(1))\n"
        "except OSError:\n"
        "    raise SystemExit(1)\n"
    )
    return subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def _policy_of_child(tmp_path: Path, realtime: int) -> tuple[int, bool]:
    group = ProcessGroup(tmp_path)
    child = group.start(f"rt{realtime}", [], argv=REPORT_POLICY, realtime=realtime)
    try:
        assert child.wait_for_log("policy", timeout=30)
        granted = child.realtime_granted
        reported = int(child.log_text().split()[1])
    finally:
        group.stop_all(timeout=2.0)
    assert not child.realtime_granted  # an exited child is not reported as real-time
    return reported, granted


def test_a_child_asked_for_realtime_gets_sched_rr_when_the_machine_allows_it(
    tmp_path: Path,
) -> None:
    reported, granted = _policy_of_child(tmp_path, 5)
    expected = os.SCHED_RR if _may_use_realtime() else os.SCHED_OTHER
    assert reported == expected
    assert granted == (expected == os.SCHED_RR)
    assert os.sched_getscheduler(0) == os.SCHED_OTHER  # the parent is untouched


def test_a_refused_realtime_request_leaves_the_child_running_normally(tmp_path: Path) -> None:
    # 100 is beyond SCHED_RR's range (1-99): the request fails like a missing privilege
    reported, granted = _policy_of_child(tmp_path, 100)
    assert reported == os.SCHED_OTHER
    assert not granted


def test_no_realtime_unless_asked(tmp_path: Path) -> None:
    reported, granted = _policy_of_child(tmp_path, 0)
    assert (reported, granted) == (os.SCHED_OTHER, False)


def test_the_systemd_units_use_the_same_realtime_scheduling() -> None:
    """A deployment by systemd schedules its services like fogpilot up and the bench."""
    units = Path(__file__).resolve().parents[2] / "deploy" / "systemd"
    seen = {}
    for unit in units.glob("fogpilot-*.service"):
        command = unit.name.removeprefix("fogpilot-").split("@")[0].split(".")[0]
        lines = dict(line.split("=", 1) for line in unit.read_text().splitlines() if "=" in line)
        assert lines.get("CPUSchedulingPolicy") == "rr", unit.name
        seen[command] = int(lines["CPUSchedulingPriority"])
    assert seen == REALTIME_PRIORITY


def test_realtime_thread_is_granted_when_allowed_and_always_restored() -> None:
    with realtime_thread(3) as granted:
        assert granted == _may_use_realtime()
        expected = os.SCHED_RR if granted else os.SCHED_OTHER
        assert os.sched_getscheduler(0) == expected
    assert os.sched_getscheduler(0) == os.SCHED_OTHER
    with realtime_thread(0) as granted:
        assert not granted and os.sched_getscheduler(0) == os.SCHED_OTHER


def test_the_gesture_service_waits_for_the_rest_and_tools_are_not_realtime() -> None:
    others = [p for command, p in REALTIME_PRIORITY.items() if command != "gesture"]
    assert 0 < realtime_priority("gesture") < min(others)
    assert realtime_priority("record") == 0 and realtime_priority("watch") == 0
    assert realtime_priority("radio", enabled=False) == 0


def test_a_child_of_a_realtime_parent_asked_for_nothing_runs_normally(tmp_path: Path) -> None:
    with realtime_thread(3) as granted:
        reported, child_granted = _policy_of_child(tmp_path, 0)
    assert (reported, child_granted) == (os.SCHED_OTHER, False), granted


def test_a_restarted_child_waits_for_its_own_ready_line_not_the_last_runs(tmp_path: Path) -> None:
    group = ProcessGroup(tmp_path)
    first = group.start("svc", [], argv=[sys.executable, "-c", "print('ready', flush=True)"])
    assert first.wait_for_log("ready", timeout=30)
    group.stop_all(timeout=2.0)
    # Same name, same (appended) log file: the first run's "ready" is still in it.
    slow = "import time; time.sleep(60); print('ready', flush=True)"
    second = group.start("svc", [], argv=[sys.executable, "-c", slow])
    try:
        assert second.log_path == first.log_path and "ready" in second.log_text()
        assert not second.wait_for_log("ready", timeout=0.5)
        assert second.run_log_text() == ""
    finally:
        group.stop_all(timeout=2.0)
