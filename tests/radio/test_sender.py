"""SetpointSender and SenderLoop on a fake clock and a recording link."""

from __future__ import annotations

import threading

import pytest

from fogpilot.core.stats import StatsRecorder
from fogpilot.schemas import Setpoint
from fogpilot.services.radio.commands import UNLOCK, Attitude, Stop
from fogpilot.services.radio.envelope import Envelope
from fogpilot.services.radio.failsafe import Failsafe, FailsafeConfig
from fogpilot.services.radio.fakes import FakeClock, RecordingLink
from fogpilot.services.radio.sender import SenderLoop, SetpointSender


def sp(seq: int = 1, **fields: object) -> Setpoint:
    base: dict[str, object] = dict(
        uav="cf1", seq=seq, stamp_ns=1, roll=0.0, pitch=0.0, yawrate=0.0, thrust=30000
    )
    base.update(fields)
    return Setpoint.model_validate(base)


def make_sender(period_s: float = 0.01) -> SetpointSender:
    return SetpointSender(Envelope(max_tilt_deg=20.0), Failsafe(FailsafeConfig()), period_s)


def test_unlock_first_then_forward_then_resend_on_period() -> None:
    sender = make_sender()
    assert sender.tick(0.0).commands == []  # no link yet
    sender.attach()
    assert sender.tick(0.0).commands == [UNLOCK]
    assert sender.offer(sp(roll=30.0), 0.001).clamped
    tick = sender.tick(0.001)
    assert tick.commands == [Attitude(20.0, 0.0, 0.0, 30000)]
    assert tick.receipt == 0.001
    assert sender.tick(0.005).commands == []  # not due
    resent = sender.tick(0.0115)
    assert resent.commands == [Attitude(20.0, 0.0, 0.0, 30000)]
    assert resent.receipt is None  # a resend is not a new setpoint


def test_steady_rate_covers_a_silent_stream() -> None:
    sender = make_sender(period_s=0.02)
    sender.attach()
    sender.offer(sp(), 0.0)
    sent = [t / 1000 for t in range(180) if sender.tick(t / 1000).commands]
    gaps = [b - a for a, b in zip(sent, sent[1:], strict=False)]
    assert len(sent) >= 9 and max(gaps) <= 0.021  # one 1 ms tick of slack


def test_idle_sender_is_not_due_again_at_once() -> None:
    sender = make_sender()
    sender.attach()
    sender.tick(0.0)
    assert sender.tick(0.02).commands == []  # nothing to send: no setpoint yet
    assert sender.next_due(0.02) == pytest.approx(0.03)


def test_setpoints_without_a_link_do_not_keep_the_sender_due() -> None:
    # Found live: while a link was down, every offered setpoint left the tick due "now",
    # and the sender thread spun a core until the link came back.
    sender = make_sender()
    sender.offer(sp(), 0.0)
    assert sender.next_due(0.0) == 0.0
    assert sender.tick(0.0).commands == []
    assert sender.next_due(0.0) == pytest.approx(0.01)
    sender.offer(sp(seq=2), 0.004)
    sender.tick(0.004)
    assert sender.next_due(0.004) == pytest.approx(0.014)
    sender.attach()  # a link: due at once, unlock then the newest setpoint
    assert sender.next_due(0.005) == 0.005
    assert sender.tick(0.005).commands[0] == UNLOCK


def test_origin_stamp_rides_on_the_first_packet_that_carries_it() -> None:
    sender = make_sender()
    sender.attach()
    sender.tick(0.0)
    sender.offer(sp(origin_stamp_ns=123), 0.001)
    sender.offer(sp(seq=2), 0.0015)  # a newer setpoint before the tick: still the first
    assert sender.tick(0.002).origin_ns == 123
    assert sender.tick(0.013).origin_ns == 0  # the resend carries nothing new
    # The stabilizer's next scheduled setpoint repeats the origin: not a first packet.
    sender.offer(sp(seq=3, origin_stamp_ns=123), 0.020)
    assert sender.tick(0.020).origin_ns == 0
    sender.offer(sp(seq=4, origin_stamp_ns=456), 0.030)  # the next stroke
    assert sender.tick(0.030).origin_ns == 456


def test_stop_control_is_urgent_and_latched_and_arm_reunlocks() -> None:
    sender = make_sender()
    sender.attach()
    sender.offer(sp(), 0.0)
    sender.tick(0.0)
    sender.control("stop", 0.002)
    assert sender.next_due(0.002) == 0.002
    assert sender.tick(0.002).commands == [Stop()]
    assert not sender.offer(sp(seq=2), 0.003).accepted
    sender.control("arm", 0.004)
    sender.offer(sp(seq=3), 0.005)
    assert sender.tick(0.005).commands == [UNLOCK, Attitude(0.0, 0.0, 0.0, 30000)]


def test_zero_thrust_after_stop_redoes_the_handshake() -> None:
    sender = make_sender()
    sender.attach()
    sender.offer(sp(), 0.0)
    sender.control("disarm", 0.001)
    sender.tick(0.001)
    assert sender.offer(sp(seq=2, thrust=0), 0.002).accepted
    assert sender.tick(0.002).commands == [UNLOCK, Attitude(0.0, 0.0, 0.0, 0)]


def test_reattach_unlocks_again() -> None:
    sender = make_sender()
    sender.attach()
    sender.tick(0.0)
    sender.detach()
    sender.offer(sp(), 0.1)
    assert sender.tick(0.1).commands == []
    sender.attach()
    assert sender.tick(0.11).commands == [UNLOCK, Attitude(0.0, 0.0, 0.0, 30000)]


def test_loop_sends_on_wake_and_records_latency() -> None:
    clock = FakeClock()
    link = RecordingLink(clock)
    stats = StatsRecorder("radio", "t")
    loop = SenderLoop(make_sender(), stats, clock)
    loop.attach(link)
    loop.step(0.0)
    loop.offer(sp())
    loop.step(0.0)
    assert link.commands() == [UNLOCK, Attitude(0.0, 0.0, 0.0, 30000)]
    summary = stats.snapshot().latency_ms["setpoint_to_crtp"]
    assert summary.count == 1 and summary.p99 == 0.0


def test_loop_survives_a_failing_link() -> None:
    clock = FakeClock()
    link = RecordingLink(clock, fail=True)
    stats = StatsRecorder("radio", "t")
    loop = SenderLoop(make_sender(), stats, clock)
    loop.attach(link)
    loop.step(0.0)
    assert stats.count("rejected", "link_send_error") == 1


def test_loop_thread_streams_in_real_time() -> None:
    link = RecordingLink()
    loop = SenderLoop(make_sender(), StatsRecorder("radio", "t"))
    stop = threading.Event()
    thread = threading.Thread(target=loop.run, args=(stop,))
    thread.start()
    try:
        loop.attach(link)
        loop.offer(sp())
        assert link.wait_for(6, timeout=5.0)
    finally:
        stop.set()
        thread.join(5.0)
    assert not thread.is_alive()
    assert link.commands()[0] == UNLOCK
