"""Network namespaces for multi-host tests: hosts joined by veth pairs, always cleaned up.

Only namespaces created here are touched, with addresses from the private /30s the caller
chooses. ``netns_unavailable()`` says why a test must skip (not root, no ``ip``, no
CAP_NET_ADMIN) instead of failing.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=10, check=check)


def netns_unavailable() -> str | None:
    """None when namespaces can be made here, else the reason to skip."""
    if shutil.which("ip") is None:
        return "no 'ip' command (Debian package iproute2)"
    if os.geteuid() != 0:
        return "network namespaces need root (CAP_NET_ADMIN)"
    probe = f"fp-probe-{os.getpid()}"
    result = _ip("netns", "add", probe, check=False)
    if result.returncode != 0:
        return f"cannot create a network namespace: {result.stderr.strip()}"
    _ip("netns", "del", probe, check=False)
    return None


@dataclass
class Link:
    """One veth pair: ``a_dev`` in ``a`` with ``a_addr``, ``b_dev`` in ``b`` with ``b_addr``."""

    a: str
    b: str
    a_dev: str
    b_dev: str
    a_addr: str  # CIDR, e.g. 10.250.1.1/30
    b_addr: str

    def set_up(self, up: bool) -> None:
        """Cut (``False``) or restore the link, from the ``a`` side."""
        state = "up" if up else "down"
        _ip("-n", self.a, "link", "set", self.a_dev, state)


@dataclass
class Netns:
    """Named namespaces (``hosts``: role -> namespace name) and the links between them."""

    hosts: dict[str, str]
    links: list[Link] = field(default_factory=list)

    def argv(self, host: str, command: Sequence[str]) -> list[str]:
        return ["ip", "netns", "exec", self.hosts[host], *command]

    def python(self, host: str, *args: str) -> list[str]:
        return self.argv(host, [sys.executable, *args])

    def connect(self, a: str, b: str, a_addr: str, b_addr: str) -> Link:
        index = len(self.links)
        link = Link(self.hosts[a], self.hosts[b], f"fpv{index}a", f"fpv{index}b", a_addr, b_addr)
        _ip(
            "-n",
            link.a,
            "link",
            "add",
            link.a_dev,
            "type",
            "veth",
            "peer",
            "name",
            link.b_dev,
            "netns",
            link.b,
        )
        for ns, dev, addr in ((link.a, link.a_dev, a_addr), (link.b, link.b_dev, b_addr)):
            _ip("-n", ns, "addr", "add", addr, "dev", dev)
            _ip("-n", ns, "link", "set", dev, "up")
        self.links.append(link)
        return link


@contextmanager
def namespaces(*roles: str) -> Iterator[Netns]:
    """Create one namespace per role (loopback up) and delete them all on exit."""
    tag = os.getpid()
    net = Netns({role: f"fp-{role}-{tag}" for role in roles})
    created: list[str] = []
    try:
        for name in net.hosts.values():
            _ip("netns", "add", name)
            created.append(name)
            _ip("-n", name, "link", "set", "lo", "up")
        yield net
    finally:
        # Deleting a namespace deletes its veth ends, and the peers with them.
        for name in created:
            _ip("netns", "del", name, check=False)
