"""Secured deployments for tests: ``fogpilot certs`` output and the shipped Zenoh configs.

The configs of deploy/zenoh/ name files under /etc/fogpilot/; here they are rewritten to a
temporary PKI directory and given test endpoints, everything else is kept as shipped.
"""

from __future__ import annotations

import argparse
import json
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import zenoh

from fogpilot.core.processes import ManagedProcess, ProcessGroup
from fogpilot.tools import certs

REPO = Path(__file__).resolve().parents[2]
ZENOH_DIR = REPO / "deploy" / "zenoh"
ETC = "/etc/fogpilot"
HOSTS = ("camera-box", "fog-server", "radio-host")


def make_pki(out: Path, sans: dict[str, list[str]] | None = None) -> Path:
    """Run ``fogpilot certs`` into ``out`` (all three hosts) and return ``out``."""
    san_args = [f"{h}={v}" for h, values in (sans or {}).items() for v in values]
    args = argparse.Namespace(out=out, hosts=",".join(HOSTS), san=san_args, days=30, force=False)
    assert certs.run(args) == 0
    return out


def load_json5(path: Path) -> dict[str, Any]:
    """The shipped files are JSON behind ``//`` comment lines (what render.py writes)."""
    text = "\n".join(line for line in path.read_text().splitlines() if not line.startswith("//"))
    data: dict[str, Any] = json.loads(text)
    return data


def shipped_config(name: str, pki_host: Path) -> dict[str, Any]:
    """deploy/zenoh/NAME.json5 with /etc/fogpilot replaced by ``pki_host``."""
    text = json.dumps(load_json5(ZENOH_DIR / f"{name}.json5")).replace(ETC, str(pki_host))
    data: dict[str, Any] = json.loads(text)
    return data


def write_router_config(
    pki: Path, host: str, out: Path, listen: list[str], connect: list[str]
) -> Path:
    """The router config of ``host`` with test endpoints, written to ``out``."""
    data = shipped_config(host, pki / host)
    data["listen"]["endpoints"] = listen
    data["connect"]["endpoints"] = connect
    out.write_text(json.dumps(data, indent=2))
    return out


def auth_file(pki: Path, host: str, user: str) -> Path:
    name = "router" if user == f"router-{host}" else user
    return pki / host / "credentials" / f"{name}.auth"


def client_config(
    endpoint: str,
    *,
    user: str | None = None,
    password: str | None = None,
    tls: dict[str, object] | None = None,
) -> zenoh.Config:
    """A client session config: loopback, no scouting, optional usrpwd and TLS files."""
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([endpoint]))
    config.insert_json5("scouting/multicast/enabled", "false")
    if user is not None:
        config.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
        config.insert_json5("transport/auth/usrpwd/password", json.dumps(password or ""))
    for key, value in (tls or {}).items():
        config.insert_json5(f"transport/link/tls/{key}", json.dumps(value))
    return config


def tls_client_files(pki: Path, host: str, name: str) -> dict[str, object]:
    """TLS settings of a client presenting ``name``'s certificate from ``pki``."""
    tls = pki / host / "tls"
    return {
        "root_ca_certificate": str(tls / "ca.pem"),
        "connect_certificate": str(tls / f"{name}.pem"),
        "connect_private_key": str(tls / f"{name}-key.pem"),
        "enable_mtls": True,
    }


def password_of(pki: Path, host: str, user: str) -> str:
    return auth_file(pki, host, user).read_text().strip().partition(":")[2]


def user_config(pki: Path, host: str, user: str, endpoint: str) -> zenoh.Config:
    """Client config logging in as ``user`` with the credentials ``fogpilot certs`` made."""
    name, _, password = auth_file(pki, host, user).read_text().strip().partition(":")
    return client_config(endpoint, user=name, password=password)


def start_router(
    group: ProcessGroup, name: str, config: Path, *, auth: Path | None = None
) -> ManagedProcess:
    args = ["router", "--config", str(config), "--instance", name]
    if auth is not None:
        args += ["--auth-file", str(auth)]
    return group.start(name, args)


def open_when_up(config_factory: Callable[[], zenoh.Config], timeout: float) -> zenoh.Session:
    """Open a session, retrying while the router is still starting."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            return zenoh.open(config_factory())
        except zenoh.ZError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


class Inbox:
    """Samples received by one subscriber, with a condition to wait on."""

    def __init__(self) -> None:
        self.keys: list[str] = []
        self.payloads: list[bytes] = []
        self._cond = threading.Condition()

    def __call__(self, sample: zenoh.Sample) -> None:
        with self._cond:
            self.keys.append(str(sample.key_expr))
            self.payloads.append(sample.payload.to_bytes())
            self._cond.notify_all()

    def wait_for(self, payload: bytes, timeout: float) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: payload in self.payloads, timeout)


@contextmanager
def subscriber(session: zenoh.Session, key: str) -> Iterator[Inbox]:
    inbox = Inbox()
    sub = session.declare_subscriber(key, inbox)
    try:
        yield inbox
    finally:
        sub.undeclare()
