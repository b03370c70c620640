"""Typed publish/subscribe over one Zenoh session, with the QoS of DESIGN.md per topic.

Every subscription decodes through :func:`fogpilot.schemas.decode` (the trust boundary):
a sample that fails is counted in ServiceStats, logged at a limited rate and dropped; the
handler only ever sees valid messages whose ids match their key.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Generic, TypeVar

import zenoh

from fogpilot.core.config import BusOptions, zenoh_config
from fogpilot.core.logs import RateLimitedLog
from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import DecodeError, Keys, Message, decode, encode, encoding_for
from fogpilot.schemas.keys import has_wildcard, parse_key

log = logging.getLogger("fogpilot.bus")

M = TypeVar("M", bound=Message)


@dataclass(frozen=True)
class Qos:
    """Publisher quality of service of one topic."""

    congestion: zenoh.CongestionControl
    priority: zenoh.Priority
    reliable: bool
    express: bool = False


_DROP, _BLOCK = zenoh.CongestionControl.DROP, zenoh.CongestionControl.BLOCK
_P = zenoh.Priority
# DESIGN.md key table. Control-plane topics block rather than shed; streams drop.
QOS: dict[str, Qos] = {
    "frame": Qos(_DROP, _P.DATA_LOW, reliable=False),
    "preview": Qos(_DROP, _P.DATA_LOW, reliable=False),
    "detection": Qos(_DROP, _P.DATA, reliable=False),
    # Express: a command must not wait in a batch for company (measured: ~5 ms otherwise).
    "gesture": Qos(_BLOCK, _P.INTERACTIVE_HIGH, reliable=True, express=True),
    "control": Qos(_BLOCK, _P.REAL_TIME, reliable=True, express=True),
    "setpoint": Qos(_DROP, _P.REAL_TIME, reliable=False, express=True),
    "telemetry": Qos(_DROP, _P.DATA_HIGH, reliable=False),
    "param": Qos(_BLOCK, _P.DATA, reliable=True),
    "param_result": Qos(_BLOCK, _P.DATA, reliable=True),
    "link": Qos(_BLOCK, _P.DATA, reliable=True),
    "state": Qos(_DROP, _P.DATA, reliable=False),
    "stats": Qos(_DROP, _P.DATA_LOW, reliable=False),
}
_DEFAULT_QOS = Qos(_DROP, _P.DATA, reliable=False)


def topic_of(key: str) -> str:
    """Counter name of a key: its last chunk (``frame``, ``setpoint``, ...)."""
    return key.rsplit("/", 1)[-1]


def open_session(
    opts: BusOptions, stop: threading.Event, *, retry: bool = True
) -> zenoh.Session | None:
    """Open a session, retrying until the router answers; None if ``stop`` is set first.

    A client started before its router waits for it rather than dying: systemd and
    ``fogpilot up`` start processes in any order. With ``retry=False`` (routers: a port
    that cannot be bound will not free itself) the first error is raised.
    """
    config_error_logged = False
    delay = 0.05
    while not stop.is_set():
        try:
            return zenoh.open(zenoh_config(opts))
        except zenoh.ZError as exc:
            if not retry:
                raise
            if not config_error_logged:
                log.warning("waiting for zenoh router %s: %s", ",".join(opts.connect) or "-", exc)
                config_error_logged = True
        stop.wait(delay)
        delay = min(delay * 2, 0.5)
    return None


class TypedPublisher(Generic[M]):
    """A Zenoh publisher for one key and one message type."""

    def __init__(
        self, session: zenoh.Session, key: str, schema: type[M], stats: StatsRecorder
    ) -> None:
        qos = QOS.get(topic_of(key), _DEFAULT_QOS)
        self.key = key
        self.topic = topic_of(key)
        self._stats = stats
        self._publisher = session.declare_publisher(
            key,
            encoding=zenoh.Encoding(encoding_for(schema)),
            congestion_control=qos.congestion,
            priority=qos.priority,
            express=qos.express,
            reliability=zenoh.Reliability.RELIABLE
            if qos.reliable
            else zenoh.Reliability.BEST_EFFORT,
        )

    def put(self, message: M) -> None:
        self._publisher.put(encode(message))
        self._stats.published(self.topic)

    def undeclare(self) -> None:
        self._publisher.undeclare()


class LatestSlot(Generic[M]):
    """Newest-wins mailbox: a slow consumer gets the latest message, never a backlog."""

    def __init__(self, stats: StatsRecorder, topic: str) -> None:
        self._cond = threading.Condition()
        self._value: M | None = None
        self._stats = stats
        self._topic = topic

    def offer(self, message: M) -> None:
        with self._cond:
            if self._value is not None:
                self._stats.dropped(self._topic)
            self._value = message
            self._cond.notify()

    def take(self, timeout: float | None = None) -> M | None:
        """The newest message not yet taken, waiting up to ``timeout`` seconds for one."""
        with self._cond:
            if self._value is None:
                self._cond.wait(timeout)
            value, self._value = self._value, None
            return value


class Bus:
    """Typed access to one Zenoh session for one process."""

    def __init__(self, session: zenoh.Session, keys: Keys, stats: StatsRecorder) -> None:
        self.session = session
        self.keys = keys
        self.stats = stats
        self._declared: list[zenoh.Subscriber[None] | TypedPublisher[Message]] = []
        self._reject_log = RateLimitedLog(logging.getLogger("fogpilot.bus.reject"))
        self._handler_log = RateLimitedLog(logging.getLogger("fogpilot.bus.handler"))

    def publisher(self, key: str, schema: type[M]) -> TypedPublisher[M]:
        publisher = TypedPublisher(self.session, key, schema, self.stats)
        self._declared.append(publisher)  # type: ignore[arg-type]
        return publisher

    def validate_sample(self, sample: zenoh.Sample, schema: type[M]) -> M | None:
        """Decode one sample at the trust boundary; None (counted, logged) if it fails."""
        key = str(sample.key_expr)
        topic = topic_of(key)
        self.stats.received(topic)
        reason = None
        message: M | None = None
        if sample.kind != zenoh.SampleKind.PUT:
            reason = "delete sample"
        elif has_wildcard(key):
            reason = "put on a wildcard key"
        else:
            try:
                message = decode(sample.payload.to_bytes(), schema)
            except DecodeError as exc:
                reason = exc.reason
            else:
                reason = _id_mismatch(key, message, self.keys.prefix)
        if reason is not None:
            self.stats.rejected(topic)
            self._reject_log.warning(topic, "rejected sample on %s: %s", key, reason)
            return None
        return message

    def subscribe(self, keyexpr: str, schema: type[M], handler: Callable[[M], None]) -> None:
        """Call ``handler`` (on a Zenoh thread) with every valid message on ``keyexpr``."""

        def on_sample(sample: zenoh.Sample) -> None:
            message = self.validate_sample(sample, schema)
            if message is None:
                return
            started = time.perf_counter()
            try:
                handler(message)
            except Exception:  # a handler bug must not kill the subscription
                self.stats.rejected("handler_error")
                self._handler_log.warning(keyexpr, "handler for %s failed", keyexpr, exc_info=True)
            self.stats.latency(
                f"handler/{topic_of(keyexpr)}", (time.perf_counter() - started) * 1e3
            )

        self._declared.append(self.session.declare_subscriber(keyexpr, on_sample))

    def latest(self, keyexpr: str, schema: type[M]) -> LatestSlot[M]:
        """Subscribe newest-wins: the returned slot holds only the most recent message."""
        slot: LatestSlot[M] = LatestSlot(self.stats, topic_of(keyexpr))
        self.subscribe(keyexpr, schema, slot.offer)
        return slot

    def close(self) -> None:
        for entity in reversed(self._declared):
            try:
                entity.undeclare()
            except zenoh.ZError:
                pass
        self._declared.clear()


def _id_mismatch(key: str, message: Message, prefix: str) -> str | None:
    """A message's ``uav``/``cam`` must name the drone or camera of its key."""
    parsed = parse_key(key, prefix)
    if parsed is None or parsed.scope not in ("uav", "cam"):
        return None
    claimed = getattr(message, parsed.scope, None)
    if claimed is not None and claimed != parsed.ident:
        return f"message names {parsed.scope} {claimed!r} but the key names {parsed.ident!r}"
    return None


class AliveWatcher:
    """Tracks ``<prefix>/alive/**`` liveliness tokens (who is up, who went away)."""

    def __init__(self, session: zenoh.Session, prefix: str) -> None:
        self._cond = threading.Condition()
        self._alive: set[str] = set()
        self._subscriber = session.liveliness().declare_subscriber(
            f"{prefix}/alive/**", self._on_sample, history=True
        )

    def _on_sample(self, sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        with self._cond:
            if sample.kind == zenoh.SampleKind.PUT:
                self._alive.add(key)
            else:
                self._alive.discard(key)
            self._cond.notify_all()

    def alive(self) -> set[str]:
        with self._cond:
            return set(self._alive)

    def is_alive(self, key: str) -> bool:
        with self._cond:
            return key in self._alive

    def wait_for(self, keys: Iterable[str], timeout: float, *, gone: bool = False) -> bool:
        """Wait until every key is alive (or, with ``gone``, none is); False on timeout."""
        wanted = set(keys)
        deadline = time.monotonic() + timeout

        def done() -> bool:
            return not (wanted & self._alive) if gone else wanted <= self._alive

        with self._cond:
            while not done():
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._cond.wait(remaining)
            return True

    def close(self) -> None:
        self._subscriber.undeclare()
