"""Fixtures for the virtual Crazyflie: the server as a real subprocess, a cflib client with
a timeout around connect (cflib's UDP link can wait forever), and in-process vehicles."""

from __future__ import annotations

import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import pytest

READY_RE = re.compile(r"ready: listening on (udp://\S+)")
READY_TIMEOUT_S = 20.0
CONNECT_TIMEOUT_S = 10.0


@dataclass
class SimProcess:
    """A running ``fogpilot sim`` and the stderr lines it printed so far."""

    proc: subprocess.Popen[str]
    uri: str = ""
    lines: list[str] = field(default_factory=list)
    _queue: queue.Queue[str] = field(default_factory=queue.Queue)
    _reader: threading.Thread | None = None

    def wait_for_line(self, pattern: str, timeout: float) -> str | None:
        """Block until a stderr line matches ``pattern`` (regex), or None after ``timeout``."""
        rx = re.compile(pattern)
        for line in self.lines:
            if rx.search(line):
                return line
        deadline = time.monotonic() + timeout
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self._queue.get(timeout=left)
            except queue.Empty:
                return None
            if rx.search(line):
                return line
        return None

    def stop(self, timeout: float = 5.0) -> tuple[int, float]:
        """SIGTERM; returns (exit code, seconds it took)."""
        start = time.monotonic()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait(5)
        took = time.monotonic() - start
        if self._reader is not None:
            self._reader.join(5)  # EOF follows the exit; then the pipe can be closed
        if self.proc.stderr is not None:
            self.proc.stderr.close()
        return code, took

    def log(self) -> str:
        return "".join(self.lines)


def _reader(sim: SimProcess) -> None:
    assert sim.proc.stderr is not None
    for line in sim.proc.stderr:
        sim.lines.append(line)
        sim._queue.put(line)


def start_sim(*args: str) -> SimProcess:
    """``python -m fogpilot sim --listen udp://127.0.0.1:0 ARGS``, waited on until ready."""
    argv = [sys.executable, "-m", "fogpilot", "sim", *args]
    if "--listen" not in args:
        argv += ["--listen", "udp://127.0.0.1:0"]
    proc = subprocess.Popen(
        argv,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
    )
    sim = SimProcess(proc)
    sim._reader = threading.Thread(target=_reader, args=(sim,), daemon=True)
    sim._reader.start()
    line = sim.wait_for_line(READY_RE.pattern, READY_TIMEOUT_S)
    if line is None:
        sim.stop()
        raise AssertionError(f"fogpilot sim not ready in {READY_TIMEOUT_S} s\n{sim.log()}")
    match = READY_RE.search(line)
    assert match is not None
    sim.uri = match.group(1)
    return sim


@pytest.fixture
def sim_factory() -> Iterator[Callable[..., SimProcess]]:
    """Start servers; each is stopped with SIGTERM at teardown and must exit 0 (before
    ``stop``'s timeout kills it: a hang fails, a slow machine does not)."""
    started: list[SimProcess] = []

    def factory(*args: str) -> SimProcess:
        sim = start_sim(*args)
        started.append(sim)
        return sim

    yield factory
    for sim in started:
        code, took = sim.stop()
        assert code == 0, f"fogpilot sim exited {code} after {took:.2f} s\n{sim.log()}"


@pytest.fixture(scope="session")
def cflib_drivers() -> None:
    import cflib.crtp

    cflib.crtp.init_drivers()


@contextmanager
def connected(uri: str, timeout: float = CONNECT_TIMEOUT_S) -> Iterator[object]:
    """A fully connected ``SyncCrazyflie`` (TOCs and param values in), or a test failure."""
    from cflib.crazyflie import Crazyflie
    from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

    scf = SyncCrazyflie(uri, cf=Crazyflie(rw_cache=None))
    done = threading.Event()
    errors: list[BaseException] = []

    def open_link() -> None:
        try:
            scf.open_link()
            scf.wait_for_params()
        except BaseException as exc:  # reported to the test thread
            errors.append(exc)
        finally:
            done.set()

    threading.Thread(target=open_link, daemon=True).start()
    if not done.wait(timeout):
        scf.close_link()
        raise AssertionError(f"cflib did not connect to {uri} within {timeout} s")
    if errors:
        raise AssertionError(f"cflib connect failed: {errors[0]!r}")
    try:
        yield scf
    finally:
        scf.close_link()


@pytest.fixture
def cf_connect(cflib_drivers: None) -> Callable[..., Any]:
    """``with cf_connect(uri) as scf:`` a connected SyncCrazyflie (see :func:`connected`)."""
    return connected
