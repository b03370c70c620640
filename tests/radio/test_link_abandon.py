"""An abandoned connection attempt is closed for good, even while cflib is still opening it."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest

from fogpilot.services.radio import link as link_module
from fogpilot.services.radio.link import CflibLink, LinkError


class _Caller:
    def __init__(self) -> None:
        self.callbacks: list[Any] = []

    def add_callback(self, cb: Any) -> None:
        self.callbacks.append(cb)


class _Driver:
    def __init__(self) -> None:
        self.closed = False

    def close(self) -> None:
        self.closed = True


class _SlowOpenCrazyflie:
    """cflib's ``Crazyflie`` as far as the adapter uses it, with an ``open_link`` that
    takes 0.3 s to set its link up and never hears from the drone (a busy machine)."""

    drivers: list[_Driver] = []

    def __init__(self, ro_cache: object = None, rw_cache: object = None) -> None:
        self.link: _Driver | None = None
        for name in ("connected", "link_established", "fully_connected"):
            setattr(self, name, _Caller())
        for name in ("connection_failed", "connection_lost", "packet_received"):
            setattr(self, name, _Caller())
        self.link_statistics = type("Stats", (), {"link_quality_updated": _Caller()})()

    def open_link(self, uri: str) -> None:
        time.sleep(0.3)
        self.link = _Driver()
        self.drivers.append(self.link)

    def close_link(self) -> None:  # as cflib's: closes the link it has, if any
        if self.link is not None:
            self.link.close()
            self.link = None


def test_an_attempt_abandoned_while_cflib_opens_it_is_closed_once_open(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(link_module, "Crazyflie", _SlowOpenCrazyflie)
    monkeypatch.setattr(link_module, "init_drivers", lambda: None)
    _SlowOpenCrazyflie.drivers = []
    attempt = CflibLink("udp://127.0.0.1:1", None)
    with pytest.raises(LinkError, match="no answer"):
        attempt.connect(5.0, threading.Event(), answer_s=0.05)
    # given up while open_link is still setting the link up: a plain close now would
    # find no link, and the socket opened after it would live on beside the next attempt
    attempt.abandon()
    assert len(_SlowOpenCrazyflie.drivers) == 1 and _SlowOpenCrazyflie.drivers[0].closed
