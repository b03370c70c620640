"""Child processes of fogpilot itself, for ``fogpilot up``, benchmarks and the test harness.

Every child is a real OS process (``python -m fogpilot ...``) with its output in a log
file, stopped with SIGTERM (then SIGKILL after a grace period) by its own PID only.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    """A port on 127.0.0.1 that is free right now (TCP by default, UDP with SOCK_DGRAM)."""
    with socket.socket(socket.AF_INET, kind) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def fogpilot_argv(*args: str) -> list[str]:
    """Command line that runs ``fogpilot ARGS`` with this interpreter."""
    return [sys.executable, "-m", "fogpilot", *args]


# Real-time round robin (SCHED_RR) for the fogpilot commands that ``fogpilot up`` and
# the benchmarks start, as the systemd units do. On a 2-core machine six or more
# processes wake up at 30-1000 Hz; under the normal scheduler a woken process often
# waits milliseconds for a core (1 camera + 1 drone, measured: capture -> CRTP p99
# 14-27 ms; under SCHED_RR 11-13 ms, also with other jobs loading both cores).
# Two levels, measured at 4 cameras + 8 drones:
# * the drone side, the router and the cameras share one priority, so they never
#   preempt one another (a ladder sim > control > router > camera did worse than no
#   real-time at all: every hop preempted the one before, the router used twice the
#   CPU, setpoints and frames came late);
# * the gesture services one level below: when the cores are full they are the ones
#   that wait (they shed frames, newest wins). Under the normal scheduler instead, any
#   other job on the machine delays them (p99 30 ms with a build running).
# The kernel keeps 5 % of every second for the normal scheduler
# (kernel.sched_rt_runtime_us), so a runaway process cannot lock the machine.
# Commands not listed (record, watch) stay under the normal scheduler.
REALTIME_PRIORITY: dict[str, int] = {
    "sim": 20,
    "router": 20,
    "radio": 20,
    "stabilizer": 20,
    "camera": 20,
    "gesture": 10,
}


def realtime_priority(command: str, enabled: bool = True) -> int:
    """SCHED_RR priority for ``fogpilot COMMAND`` (0: the normal scheduler)."""
    return REALTIME_PRIORITY.get(command, 0) if enabled else 0


@contextmanager
def realtime_thread(priority: int) -> Iterator[bool]:
    """Run the calling thread (and the threads it starts meanwhile) under SCHED_RR at
    ``priority``, then back under the normal scheduler. Yields whether it was granted."""
    if priority <= 0:
        yield False
        return
    try:
        os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(priority))
    except OSError:
        yield False
        return
    try:
        yield True
    finally:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def _scheduling(nice: int, realtime: int) -> Callable[[], None] | None:
    """Runs in the child before exec: lowers its priority by ``nice``; asks for SCHED_RR
    at ``realtime`` when > 0 (without the privilege, CAP_SYS_NICE or an RLIMIT_RTPRIO,
    the child keeps the normal scheduler; :attr:`ManagedProcess.realtime_granted` tells
    the parent which it got), and otherwise puts it under the normal scheduler even when
    the parent runs real-time (a fork inherits its parent's policy). None when there is
    nothing to change (the common case: no hook in the fork)."""
    if not nice and not realtime and os.sched_getscheduler(0) == os.SCHED_OTHER:
        return None

    def apply() -> None:
        if nice:
            os.nice(nice)
        try:
            if realtime > 0:
                os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(realtime))
            elif os.sched_getscheduler(0) != os.SCHED_OTHER:
                os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            pass

    return apply


@dataclass
class ManagedProcess:
    """One child process with its log file."""

    name: str
    argv: list[str]
    log_path: Path
    popen: subprocess.Popen[bytes] | None = None
    nice: int = 0  # added to the child's niceness (> 0: yields the CPU to the others)
    realtime: int = 0  # SCHED_RR priority asked for (0: the normal scheduler)
    _log: IO[bytes] | None = field(default=None, repr=False)
    # Where this run's output begins in the (appended) log file: a restarted child's log
    # still holds its previous run's lines, which must not answer ``wait_for_log``.
    _log_start: int = field(default=0, repr=False)

    def start(self, env: dict[str, str] | None = None) -> ManagedProcess:
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(self.log_path, "ab")  # closed in stop()
        self._log_start = self._log.tell()
        self.popen = subprocess.Popen(
            self.argv,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env={**os.environ, **(env or {})},
            preexec_fn=_scheduling(self.nice, self.realtime),
        )
        return self

    @property
    def pid(self) -> int:
        assert self.popen is not None, "not started"
        return self.popen.pid

    @property
    def realtime_granted(self) -> bool:
        """Whether the running child is under SCHED_RR (False once it has exited)."""
        try:
            return self.alive() and os.sched_getscheduler(self.pid) == os.SCHED_RR
        except OSError:
            return False

    @property
    def returncode(self) -> int | None:
        return None if self.popen is None else self.popen.poll()

    def alive(self) -> bool:
        return self.popen is not None and self.popen.poll() is None

    def signal(self, signum: int) -> None:
        if self.alive():
            assert self.popen is not None
            self.popen.send_signal(signum)

    def wait(self, timeout: float) -> int | None:
        if self.popen is None:
            return None
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, timeout: float = 5.0) -> int | None:
        """SIGTERM, wait up to ``timeout`` s, then SIGKILL. Returns the exit code."""
        if self.popen is None:
            return None
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGTERM)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(5.0)
        if self._log is not None:
            self._log.close()
            self._log = None
        return self.popen.returncode

    def log_text(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def run_log_text(self) -> str:
        """What the current (or last) run wrote, without earlier runs' lines."""
        try:
            with open(self.log_path, "rb") as log:
                log.seek(self._log_start)
                return log.read().decode(errors="replace")
        except OSError:
            return ""

    def wait_for_log(self, needle: str, timeout: float) -> bool:
        """Poll this run's log for ``needle`` (for children that have no liveliness token)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if needle in self.run_log_text():
                return True
            if not self.alive():
                return needle in self.run_log_text()
            time.sleep(0.05)
        return False


@dataclass
class ProcessGroup:
    """A set of children started together and stopped in reverse order."""

    log_dir: Path
    processes: dict[str, ManagedProcess] = field(default_factory=dict)

    def start(
        self,
        name: str,
        args: Sequence[str],
        *,
        env: dict[str, str] | None = None,
        argv: Sequence[str] | None = None,
        nice: int = 0,
        realtime: int = 0,
    ) -> ManagedProcess:
        if name in self.processes and self.processes[name].alive():
            raise ValueError(f"{name} is already running")
        command = list(argv) if argv is not None else fogpilot_argv(*args)
        process = ManagedProcess(
            name, command, self.log_dir / f"{name}.log", nice=nice, realtime=realtime
        )
        self.processes[name] = process.start(env)
        return process

    def stop_all(self, timeout: float = 5.0) -> dict[str, int | None]:
        codes = {}
        for name in reversed(list(self.processes)):
            codes[name] = self.processes[name].stop(timeout)
        return codes

    def dead(self) -> list[str]:
        """Names of children that have exited."""
        return [name for name, p in self.processes.items() if not p.alive()]
