"""Which firmware parameters the fog side may change, and within which bounds.

Only controller gains are writable from the bus: anything else (motor power, arming,
estimator choice ...) stays with the operator's own tools. Each name has its own range so
a corrupted or hostile request cannot zero a loop or make it ring.
"""

from __future__ import annotations

import itertools
import math
import queue
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

from fogpilot.schemas import ParamResult, ParamUpdate


@dataclass(frozen=True)
class Bounds:
    """Inclusive range of one parameter, in its firmware unit."""

    low: float
    high: float

    def __contains__(self, value: float) -> bool:
        return math.isfinite(value) and self.low <= value <= self.high


def _gains(group: str, axes: tuple[str, ...], kp: float, ki: float, kd: float) -> dict[str, Bounds]:
    limits = {"kp": kp, "ki": ki, "kd": kd}
    return {
        f"{group}.{axis}_{term}": Bounds(0.0, high)
        for axis in axes
        for term, high in limits.items()
    }


# Firmware defaults (reference/crtp.md) sit well inside: rate roll/pitch 250/500/2.5,
# attitude 6/3/0, yaw rate 120/16.7/0, attitude yaw 6/1/0.35.
DEFAULT_ALLOWED: dict[str, Bounds] = {
    **_gains("pid_rate", ("roll", "pitch"), kp=1000.0, ki=2000.0, kd=20.0),
    **_gains("pid_rate", ("yaw",), kp=500.0, ki=200.0, kd=10.0),
    **_gains("pid_attitude", ("roll", "pitch", "yaw"), kp=30.0, ki=20.0, kd=5.0),
}


def parse_allow(spec: str) -> tuple[str, Bounds]:
    """``group.name=LOW:HIGH`` from the command line."""
    name, _, span = spec.partition("=")
    low, _, high = span.partition(":")
    try:
        bounds = Bounds(float(low), float(high))
    except ValueError:
        raise ValueError(f"expected group.name=LOW:HIGH, got {spec!r}") from None
    if "." not in name or not bounds.low <= bounds.high:
        raise ValueError(f"expected group.name=LOW:HIGH with LOW <= HIGH, got {spec!r}")
    return name, bounds


class ParamPolicy:
    """The allow-list check applied before anything goes to the drone."""

    def __init__(self, allowed: Mapping[str, Bounds] | None = None) -> None:
        self.allowed = dict(DEFAULT_ALLOWED if allowed is None else allowed)

    def check(self, update: ParamUpdate) -> str | None:
        """None when ``update`` may be applied, else the reason it may not."""
        bounds = self.allowed.get(update.name)
        if bounds is None:
            return f"{update.name} is not an allowed parameter"
        if update.value not in bounds:
            return f"{update.name}={update.value} outside [{bounds.low}, {bounds.high}]"
        return None


class ParamTarget(Protocol):
    """The drone side: set one parameter and return the value it echoed."""

    def set_param(self, name: str, value: float, timeout_s: float) -> float:
        """Raises on failure (not connected, not in the TOC, no echo in time)."""


def result(
    update: ParamUpdate, seq: int, *, applied: float | None = None, error: str = ""
) -> ParamResult:
    """The ParamResult answering ``update``."""
    return ParamResult(
        uav=update.uav,
        seq=seq,
        stamp_ns=time.time_ns(),
        name=update.name,
        requested=update.value,
        ok=not error,
        applied=applied if applied is None or abs(applied) <= 1e9 else None,
        error=error[:200],
        request_seq=update.seq,
    )


class ParamWorker:
    """Applies allowed updates one at a time on its own thread (cflib's set is blocking).

    ``target()`` returns the current drone link or None while disconnected; ``publish``
    gets every ParamResult; ``on_reject`` is called for each policy refusal.
    """

    def __init__(
        self,
        policy: ParamPolicy,
        target: Callable[[], ParamTarget | None],
        publish: Callable[[ParamResult], None],
        on_reject: Callable[[str], None],
        timeout_s: float = 2.0,
    ) -> None:
        self.policy = policy
        self._target = target
        self._publish = publish
        self._on_reject = on_reject
        self._timeout_s = timeout_s
        self._queue: queue.Queue[ParamUpdate | None] = queue.Queue(maxsize=64)
        self._seq = itertools.count(1)  # next() is atomic: both threads answer
        self._thread = threading.Thread(target=self._run, name="params", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def submit(self, update: ParamUpdate) -> None:
        """Check ``update`` now; queue it for the drone when it passes."""
        error = self.policy.check(update)
        if error is None:
            try:
                self._queue.put_nowait(update)
                return
            except queue.Full:
                error = "too many pending parameter updates"
        self._on_reject(error)
        self._answer(update, error=error)

    def close(self, timeout_s: float = 1.0) -> None:
        self._queue.put(None)
        if self._thread.is_alive():
            self._thread.join(timeout_s)

    def _answer(
        self, update: ParamUpdate, *, applied: float | None = None, error: str = ""
    ) -> None:
        self._publish(result(update, next(self._seq), applied=applied, error=error))

    def _run(self) -> None:
        while (update := self._queue.get()) is not None:
            target = self._target()
            if target is None:
                self._answer(update, error="not connected to the drone")
                continue
            try:
                applied = target.set_param(update.name, update.value, self._timeout_s)
            except Exception as exc:  # cflib raises bare Exception, KeyError, AttributeError
                self._answer(update, error=f"{type(exc).__name__}: {exc}")
            else:
                self._answer(update, applied=applied)
