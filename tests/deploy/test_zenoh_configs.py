"""The Zenoh configs of deploy/zenoh/: rendered from render.py, and accepted by zenoh.

Zenoh rejects unknown keys and malformed ACLs when a session opens, so every shipped file
is opened here (router configs with their /etc/fogpilot paths pointed at test PKI files).
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest
import zenoh

from fogpilot.core.processes import free_port
from fogtest.secure import ZENOH_DIR, load_json5, make_pki, shipped_config

ROUTERS = ["camera-box", "fog-server", "radio-host"]


def render_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("render", ZENOH_DIR / "render.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_shipped_files_are_what_render_py_writes() -> None:
    rendered: dict[str, str] = render_module().rendered()
    shipped = {p.name for p in ZENOH_DIR.glob("*.json5")}
    assert shipped == set(rendered)
    for name, text in rendered.items():
        assert (ZENOH_DIR / name).read_text() == text, f"{name}: run deploy/zenoh/render.py"


@pytest.mark.parametrize("name", sorted(p.stem for p in ZENOH_DIR.glob("*.json5")))
def test_scouting_and_gossip_off(name: str) -> None:
    scouting = load_json5(ZENOH_DIR / f"{name}.json5")["scouting"]
    assert scouting == {"multicast": {"enabled": False}, "gossip": {"enabled": False}}


def test_routers_are_default_deny_and_linked() -> None:
    for host in ROUTERS:
        data = load_json5(ZENOH_DIR / f"{host}.json5")
        assert data["mode"] == "router"
        acl = data["access_control"]
        assert acl["enabled"] is True and acl["default_permission"] == "deny"
        assert all(rule["permission"] == "allow" for rule in acl["rules"])
        assert data["transport"]["link"]["tls"]["enable_mtls"] is True
    for host in ("camera-box", "radio-host"):
        connect = load_json5(ZENOH_DIR / f"{host}.json5")["connect"]["endpoints"]
        assert connect == ["tls/fog-server:7448"]


@pytest.fixture(scope="module")
def pki(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_pki(tmp_path_factory.mktemp("pki"))


@pytest.mark.parametrize("host", ROUTERS)
def test_router_config_opens(pki: Path, host: str) -> None:
    data = shipped_config(host, pki / host)
    data["listen"]["endpoints"] = [f"tcp/127.0.0.1:{free_port()}", f"tls/127.0.0.1:{free_port()}"]
    data["connect"]["endpoints"] = []
    with zenoh.open(zenoh.Config.from_json5(json.dumps(data))):
        pass


@pytest.mark.parametrize("name", [f"{h}-client" for h in ROUTERS] + ["operator-remote"])
def test_client_config_opens_against_a_router(pki: Path, name: str) -> None:
    """Client configs are checked by a session on a plain router at their endpoint."""
    port = free_port()
    router = zenoh.Config()
    router.insert_json5("mode", '"router"')
    router.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    router.insert_json5("scouting/multicast/enabled", "false")
    data = shipped_config(name, pki / "fog-server")
    data["connect"]["endpoints"] = [f"tcp/127.0.0.1:{port}"]
    with zenoh.open(router), zenoh.open(zenoh.Config.from_json5(json.dumps(data))):
        pass
