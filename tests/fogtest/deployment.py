"""Three secured routers on loopback, as deployed: camera-box and radio-host connect to the
fog-server over mutual TLS; each router has its ACL and usrpwd dictionary from
``fogpilot certs``. Used by the security and deployment tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from fogpilot.core.bus import AliveWatcher
from fogpilot.core.processes import ProcessGroup, free_port
from fogtest.secure import (
    HOSTS,
    auth_file,
    make_pki,
    open_when_up,
    start_router,
    user_config,
    write_router_config,
)

UP_TIMEOUT_S = 20.0


@dataclass
class Deployment:
    pki: Path
    group: ProcessGroup
    local: dict[str, str]  # host -> tcp endpoint of its router for local services
    fog_tls: str  # the fog-server's TLS endpoint (routers, remote operators)
    sessions: list[zenoh.Session] = field(default_factory=list)

    def session(self, host: str, user: str) -> zenoh.Session:
        """A client session of ``user`` on ``host``'s router, closed at teardown."""
        endpoint = self.local[host]
        session = open_when_up(lambda: user_config(self.pki, host, user, endpoint), UP_TIMEOUT_S)
        self.sessions.append(session)
        return session

    def close(self) -> dict[str, int | None]:
        for session in self.sessions:
            session.close()
        return self.group.stop_all()


def start_deployment(tmp: Path) -> Deployment:
    """Start the three routers and wait until both uplinks are established."""
    pki = make_pki(tmp / "pki")
    group = ProcessGroup(tmp / "logs")
    local = {host: f"tcp/127.0.0.1:{free_port()}" for host in HOSTS}
    fog_tls = f"tls/127.0.0.1:{free_port()}"
    for host in HOSTS:
        listen = [local[host]] + ([fog_tls] if host == "fog-server" else [])
        connect = [] if host == "fog-server" else [fog_tls]
        config = write_router_config(pki, host, tmp / f"{host}.json5", listen, connect)
        start_router(group, host, config, auth=auth_file(pki, host, f"router-{host}"))
    deployment = Deployment(pki, group, local, fog_tls)
    try:
        watcher = AliveWatcher(deployment.session("fog-server", "operator"), "fogpilot")
        routers = [f"fogpilot/alive/router/{h}" for h in HOSTS]
        if not watcher.wait_for(routers, UP_TIMEOUT_S):
            logs = "\n".join(f"--- {n}\n{p.log_text()}" for n, p in group.processes.items())
            raise AssertionError(f"routers not linked: {watcher.alive()}\n{logs}")
    except BaseException:
        deployment.close()
        raise
    return deployment
