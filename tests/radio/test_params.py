"""The parameter allow-list and the worker that applies and answers updates."""

from __future__ import annotations

import queue

import pytest

from fogpilot.schemas import ParamResult, ParamUpdate
from fogpilot.services.radio.params import Bounds, ParamPolicy, ParamWorker, parse_allow


def update(name: str, value: float, seq: int = 7) -> ParamUpdate:
    return ParamUpdate(uav="cf1", seq=seq, stamp_ns=1, name=name, value=value)


def test_policy_allows_gains_within_bounds_only() -> None:
    policy = ParamPolicy()
    assert policy.check(update("pid_rate.roll_ki", 500.0)) is None
    assert policy.check(update("pid_attitude.yaw_kd", 0.35)) is None
    assert "not an allowed" in (policy.check(update("motorPowerSet.enable", 1.0)) or "")
    assert "outside" in (policy.check(update("pid_rate.roll_kp", -1.0)) or "")
    assert "outside" in (policy.check(update("pid_rate.roll_kp", 5000.0)) or "")


def test_parse_allow() -> None:
    assert parse_allow("flightmode.stabModeRoll=0:1") == ("flightmode.stabModeRoll", Bounds(0, 1))
    for bad in ("nodot=0:1", "a.b=1:0", "a.b=x:1"):
        with pytest.raises(ValueError):
            parse_allow(bad)


class FakeTarget:
    def __init__(self) -> None:
        self.applied: list[tuple[str, float]] = []

    def set_param(self, name: str, value: float, timeout_s: float) -> float:
        if name.endswith("_kd"):
            raise KeyError(f"{name} not in param TOC")
        self.applied.append((name, value))
        return value


def test_worker_applies_allowed_and_answers_everything() -> None:
    target = FakeTarget()
    results: queue.Queue[ParamResult] = queue.Queue()
    refused: list[str] = []
    worker = ParamWorker(ParamPolicy(), lambda: target, results.put, refused.append)
    worker.start()
    try:
        worker.submit(update("pid_rate.roll_ki", 400.0, seq=1))
        worker.submit(update("system.forceArm", 1.0, seq=2))
        worker.submit(update("pid_rate.roll_kd", 2.0, seq=3))
        got = {r.request_seq: r for r in (results.get(timeout=5) for _ in range(3))}
    finally:
        worker.close()
    assert got[1].ok and got[1].applied == 400.0
    assert not got[2].ok and "not an allowed" in got[2].error
    assert not got[3].ok and "KeyError" in got[3].error
    assert target.applied == [("pid_rate.roll_ki", 400.0)]
    assert len(refused) == 1


def test_worker_without_link_answers_not_connected() -> None:
    results: queue.Queue[ParamResult] = queue.Queue()
    worker = ParamWorker(ParamPolicy(), lambda: None, results.put, lambda _r: None)
    worker.start()
    try:
        worker.submit(update("pid_rate.roll_ki", 400.0))
        assert "not connected" in results.get(timeout=5).error
    finally:
        worker.close()
