"""In-repo fakes of the hardware edges, for tests and dry runs: a link and a clock."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

from fogpilot.services.radio.commands import Command


class FakeClock:
    """A monotonic clock that moves only when told to (s)."""

    def __init__(self, start: float = 1000.0) -> None:
        self.now = start

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> float:
        self.now += seconds
        return self.now


@dataclass
class RecordingLink:
    """A :class:`~fogpilot.services.radio.commands.CommandLink` that records what it got."""

    clock: FakeClock | None = None
    sent: list[tuple[float, Command]] = field(default_factory=list)
    notified: int = 0
    fail: bool = False
    _cond: threading.Condition = field(default_factory=threading.Condition, repr=False)

    def send(self, command: Command) -> None:
        if self.fail:
            raise OSError("fake link down")
        with self._cond:
            self.sent.append((self.clock() if self.clock else 0.0, command))
            self._cond.notify_all()

    def notify_stop(self) -> None:
        self.notified += 1

    def commands(self) -> list[Command]:
        with self._cond:
            return [command for _, command in self.sent]

    def wait_for(self, count: int, timeout: float) -> bool:
        """Wait until at least ``count`` commands were sent (real time, s)."""
        with self._cond:
            return self._cond.wait_for(lambda: len(self.sent) >= count, timeout)
