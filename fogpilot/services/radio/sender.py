"""The setpoint stream to the drone: envelope, failsafe, thrust-lock handshake and resend.

:class:`SetpointSender` is pure (every call takes ``now``, seconds on a monotonic clock);
:class:`SenderLoop` is the thread that drives it against a real or fake link.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from fogpilot.core.logs import RateLimitedLog
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Setpoint
from fogpilot.services.radio.commands import UNLOCK, Command, CommandLink
from fogpilot.services.radio.envelope import Envelope, EnvelopeError, apply_envelope
from fogpilot.services.radio.failsafe import Failsafe, FailsafeState

DEFAULT_PERIOD_S = 0.01  # 100 Hz resend: twice the firmware's 50 Hz expectation


@dataclass
class Tick:
    """What one tick sends, the receipt time (s) of the newest setpoint among it and the
    origin stamp (ns, capture of the gesture's frame) of a moved target it is the first to
    carry (0: none)."""

    commands: list[Command] = field(default_factory=list)
    receipt: float | None = None
    origin_ns: int = 0


@dataclass(frozen=True)
class Offer:
    """Outcome of offering one decoded setpoint to the sender."""

    accepted: bool
    clamped: bool = False
    reason: str = ""


class SetpointSender:
    """Newest setpoint, resent every ``period_s``, behind the envelope and the failsafe."""

    def __init__(self, envelope: Envelope, failsafe: Failsafe, period_s: float = DEFAULT_PERIOD_S):
        if period_s <= 0:
            raise ValueError("period_s must be > 0")
        self.envelope = envelope
        self.failsafe = failsafe
        self.period_s = period_s
        self._attached = False
        self._need_unlock = False
        self._urgent = False  # send at the next tick, not at the next period
        self._receipt: float | None = None
        self._origin_ns = 0  # of an offered setpoint not sent yet
        self._seen_origin_ns = 0  # newest origin offered: later copies are not "first"
        self._last_sent = float("-inf")

    @property
    def state(self) -> FailsafeState:
        return self.failsafe.state

    def attach(self) -> None:
        """A new link is up: the firmware's thrust lock must be opened again."""
        self._attached, self._need_unlock, self._urgent = True, True, True

    def detach(self) -> None:
        self._attached = False

    def offer(self, setpoint: Setpoint, now: float) -> Offer:
        """Take a decoded setpoint received at ``now``."""
        try:
            command, clamped = apply_envelope(setpoint, self.envelope)
        except EnvelopeError as exc:
            return Offer(False, reason=str(exc))
        was_latched = self.failsafe.state in ("descend", "stopped")
        if not self.failsafe.setpoint(command, now):
            return Offer(False, clamped, f"ignored while {self.failsafe.state}")
        if was_latched:
            self._need_unlock = True
        self._urgent, self._receipt = True, now
        # The stabilizer repeats a stroke's origin on its next scheduled setpoint (in case
        # the extra one is dropped); only the first packet carrying it measures the stroke.
        if setpoint.origin_stamp_ns and setpoint.origin_stamp_ns != self._seen_origin_ns:
            self._origin_ns = self._seen_origin_ns = setpoint.origin_stamp_ns
        return Offer(True, clamped)

    def control(self, action: str, now: float) -> None:
        """Operator action: ``stop``/``disarm`` latch a stop now, ``arm`` releases it."""
        if action in ("stop", "disarm"):
            self.failsafe.stop(now, f"{action} command")
            self._urgent = True
        elif action == "arm":
            if self.failsafe.state in ("descend", "stopped"):
                self._need_unlock = True
            self.failsafe.arm(now)

    def height(self, z: float | None, now: float) -> None:
        self.failsafe.height(z, now)

    def next_due(self, now: float) -> float:
        """Monotonic time (s) of the next tick that has something to do."""
        if self._urgent:
            return now
        return self._last_sent + self.period_s

    def tick(self, now: float) -> Tick:
        """The commands to hand to the link at ``now`` (empty when not due)."""
        out = Tick()
        if not self._attached:
            # Nothing can go out; a setpoint offered meanwhile must not keep the tick due
            # (the sender thread would spin until a link attaches, which re-arms it).
            self._urgent, self._last_sent = False, now
            return out
        if not self._urgent and now < self._last_sent + self.period_s:
            return out
        if self._need_unlock:
            out.commands.append(UNLOCK)
            self._need_unlock = False
        command = self.failsafe.command(now)
        if command is not None:
            out.commands.append(command)
            if self.failsafe.state == "none":
                out.receipt, self._receipt = self._receipt, None
                out.origin_ns, self._origin_ns = self._origin_ns, 0
        # Advance even when nothing went out, or an idle stream would be due forever (spin).
        self._urgent, self._last_sent = False, now
        return out


class SenderLoop:
    """Runs a :class:`SetpointSender` on its own thread against whatever link is attached.

    Setpoints are sent as soon as they arrive (woken, not polled) and resent on the period;
    the receipt-to-handoff latency of every new setpoint goes into ``stats`` in ms
    (``setpoint_to_crtp``), and so does, for the first packet carrying a moved target,
    the time since the capture of the frame that moved it (``capture_to_crtp``).
    """

    def __init__(
        self,
        sender: SetpointSender,
        stats: StatsRecorder,
        clock: Callable[[], float] = time.monotonic,
        log: logging.Logger | None = None,
    ) -> None:
        self.sender = sender
        self._stats = stats
        self._clock = clock
        self._cond = threading.Condition()
        self._link: CommandLink | None = None
        self._log = RateLimitedLog(log or logging.getLogger("fogpilot.radio.sender"))
        self.sent = 0

    def attach(self, link: CommandLink) -> None:
        with self._cond:
            self._link = link
            self.sender.attach()
            self._cond.notify()

    def detach(self) -> None:
        with self._cond:
            self._link = None
            self.sender.detach()

    def offer(self, setpoint: Setpoint, receipt: float | None = None) -> Offer:
        with self._cond:
            result = self.sender.offer(setpoint, self._clock() if receipt is None else receipt)
            self._cond.notify()
        return result

    def control(self, action: str) -> None:
        with self._cond:
            self.sender.control(action, self._clock())
            self._cond.notify()

    def height(self, z: float | None) -> None:
        with self._cond:
            self.sender.height(z, self._clock())

    def snapshot(self) -> tuple[FailsafeState, float | None, str]:
        """Failsafe state, setpoint age in s and the reason of the last transition."""
        with self._cond:
            failsafe, now = self.sender.failsafe, self._clock()
            return failsafe.update(now), failsafe.age(now), failsafe.reason

    def step(self, timeout_s: float) -> None:
        """Wait until something is due (at most ``timeout_s``), then send it."""
        with self._cond:
            now = self._clock()
            wait = self.sender.next_due(now) - now
            if wait > 0:
                self._cond.wait(min(wait, timeout_s))
                now = self._clock()
            tick = self.sender.tick(now)
            link = self._link
        if link is not None and tick.commands:
            self._send(link, tick)

    def _send(self, link: CommandLink, tick: Tick) -> None:
        for command in tick.commands:
            try:
                link.send(command)
            except Exception:  # a dying link must not kill the stream thread
                self._stats.rejected("link_send_error")
                self._log.warning("send", "sending %s failed", command, exc_info=True)
                return
            self.sent += 1
        if tick.receipt is not None:
            self._stats.latency("setpoint_to_crtp", (self._clock() - tick.receipt) * 1e3)
        if tick.origin_ns:
            # The send has returned: on a UDP link the datagram is in the drone's (the
            # virtual Crazyflie's) socket; on a radio link, in the Crazyradio's queue.
            self._stats.latency("capture_to_crtp", (time.time_ns() - tick.origin_ns) / 1e6)

    def run(self, stop: threading.Event, idle_s: float = 0.05) -> None:
        """Send until ``stop`` is set."""
        while not stop.is_set():
            self.step(idle_s)

    def wake(self) -> None:
        with self._cond:
            self._cond.notify()
