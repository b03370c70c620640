"""The absolute-deadline pacer the camera and the stabilizer share, on a fake clock."""

from __future__ import annotations

import pytest

from fogpilot.core.pacing import Pacer


def _run(pacer: Pacer, busy_s: list[float]) -> tuple[list[float], int]:
    """Drive a loop that spends ``busy_s[k]`` on its k-th tick; return when each ran and
    how many ticks it shed."""
    now = pacer.start_s
    ran: list[float] = []
    shed = 0
    for busy in busy_s:
        now = max(now, pacer.due_s())  # wait for the deadline
        late = pacer.frames_late(now)
        pacer.advance(late)
        shed += late
        pacer.advance()
        ran.append(now)
        now += busy
    return ran, shed


def test_on_time_ticks_land_on_the_grid_with_no_drift() -> None:
    pacer = Pacer(50.0, 10.0)
    ran, shed = _run(pacer, [0.005] * 1000)
    assert shed == 0
    assert ran[0] == pytest.approx(10.0) and ran[-1] == pytest.approx(10.0 + 999 * 0.02)


def test_a_late_tick_runs_at_once_without_shifting_the_next_deadline() -> None:
    pacer = Pacer(50.0, 0.0)
    ran, shed = _run(pacer, [0.005, 0.035, 0.005, 0.005])
    # tick 1 overran into tick 2's slot by 0.02 s (less than a period): tick 2 runs late,
    # tick 3 is back on its own deadline.
    assert shed == 0
    assert ran == pytest.approx([0.0, 0.02, 0.055, 0.06])


def test_a_stall_of_several_periods_sheds_them_instead_of_bursting() -> None:
    pacer = Pacer(50.0, 0.0)
    ran, shed = _run(pacer, [0.005, 0.105, 0.005, 0.005])
    # tick 1 ran at 0.02 and stalled to 0.125: deadlines 0.04..0.12 (5 ticks) are behind;
    # 0.04, 0.06, 0.08, 0.10 are shed whole, 0.12 runs late at once, then the grid resumes.
    assert shed == 4
    assert ran == pytest.approx([0.0, 0.02, 0.125, 0.14])
    assert all(b - a > 0.01 for a, b in zip(ran, ran[1:], strict=False))  # no burst


def test_rate_must_be_positive() -> None:
    with pytest.raises(ValueError):
        Pacer(0.0, 0.0)
