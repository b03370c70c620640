"""The systemd units of deploy/systemd/, checked by systemd itself (``systemd-analyze``).

The units run /opt/fogpilot/venv/bin/fogpilot; verification needs an executable there, so
each unit is checked as a copy whose ExecStart points at a stub in a temporary directory
(templates as an instance, ``fogpilot-camera@x1.service``). Nothing is installed.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
UNITS = sorted((REPO / "deploy" / "systemd").glob("*.service"))
BIN = "/opt/fogpilot/venv/bin/fogpilot"
ENV_FILES = sorted((REPO / "deploy" / "env").glob("*.env"))
MAX_EXPOSURE = 3.0  # systemd-analyze security: 0 (locked down) .. 10 (exposed)

pytestmark = pytest.mark.skipif(
    shutil.which("systemd-analyze") is None,
    reason="systemd-analyze not installed (Debian package 'systemd'); units not verified",
)


def staged(tmp_path: Path) -> list[Path]:
    stub = tmp_path / "fogpilot"
    stub.write_text("#!/bin/sh\nexit 0\n")
    stub.chmod(0o755)
    copies = []
    for unit in UNITS:
        copy = tmp_path / unit.name.replace("@.", "@x1.")
        copy.write_text(unit.read_text().replace(BIN, str(stub)))
        copies.append(copy)
    return copies


def analyze(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["systemd-analyze", *args], capture_output=True, text=True, timeout=60, cwd=cwd
    )


def test_every_service_has_a_unit() -> None:
    names = {u.name for u in UNITS}
    for service in ("camera@", "gesture@", "stabilizer@", "radio@", "sim@", "router"):
        assert any(n.startswith(f"fogpilot-{service}") for n in names), names


def test_units_verify_cleanly(tmp_path: Path) -> None:
    """No error and no warning: systemd ignores unknown keys with a warning only."""
    result = analyze("verify", *map(str, staged(tmp_path)), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "" and result.stderr.strip() == "", result.stderr


def test_verification_catches_a_broken_unit(tmp_path: Path) -> None:
    """The control case: the check above would see a typo."""
    unit = staged(tmp_path)[0]
    unit.write_text(unit.read_text().replace("ProtectSystem=strict", "ProtectSystem=strikt"))
    result = analyze("verify", str(unit), cwd=tmp_path)
    assert "strikt" in result.stderr


@pytest.mark.parametrize("unit", UNITS, ids=lambda u: u.name)
def test_unit_is_hardened(unit: Path) -> None:
    text = unit.read_text()
    for line in (
        "User=fogpilot",
        "NoNewPrivileges=yes",
        "ProtectSystem=strict",
        "PrivateTmp=yes",
        "Restart=on-failure",
        "After=network-online.target",
        "Wants=network-online.target",
        "EnvironmentFile=/etc/fogpilot/host.env",
        "CapabilityBoundingSet=\n",
    ):
        assert line in text, f"{unit.name}: missing {line!r}"
    if "sim@" not in unit.name:  # the sim speaks UDP only, without the notify protocol
        assert "Type=notify" in text and re.search(r"^WatchdogSec=\d+", text, re.M)
        assert "LoadCredential=zenoh-auth:" in text


def test_exposure_is_low(tmp_path: Path) -> None:
    for copy in staged(tmp_path):
        result = analyze("security", "--offline=yes", str(copy), cwd=tmp_path)
        match = re.search(r"Overall exposure level for \S+: ([\d.]+)", result.stdout)
        assert match, result.stdout + result.stderr
        assert float(match.group(1)) <= MAX_EXPOSURE, f"{copy.name}: {match.group(1)}"


def test_radio_unit_reaches_the_dongle_and_caches_the_toc() -> None:
    text = (REPO / "deploy" / "systemd" / "fogpilot-radio@.service").read_text()
    assert "SupplementaryGroups=plugdev" in text
    assert "DeviceAllow=char-usb_device rw" in text
    assert "CacheDirectory=fogpilot/radio-%i" in text
    assert "--toc-cache /var/cache/fogpilot/radio-%i" in text


@pytest.mark.parametrize("env", ENV_FILES, ids=lambda e: e.name)
def test_env_file_names_its_role_configs(env: Path) -> None:
    role = env.stem
    values = dict(
        line.split("=", 1)
        for line in env.read_text().splitlines()
        if line and not line.startswith("#")
    )
    assert values["FOGPILOT_ROLE"] == role
    assert values["FOGPILOT_ZENOH_CONFIG"] == f"/etc/fogpilot/zenoh/{role}-client.json5"
    assert (REPO / "deploy" / "zenoh" / f"{role}.json5").exists()
    assert (REPO / "deploy" / "zenoh" / f"{role}-client.json5").exists()
    assert "FOGPILOT_MODE" not in values, "would turn the router into a client"
