"""``fogpilot certs``: what it writes, with which modes, and that it never overwrites."""

from __future__ import annotations

import argparse
import ipaddress
import stat
from pathlib import Path

import pytest
from cryptography import x509
from cryptography.x509.oid import NameOID

from fogpilot.tools import certs


def run(out: Path, *extra: str) -> int:
    parser = argparse.ArgumentParser()
    certs.add_arguments(parser)
    return certs.run(parser.parse_args(["--out", str(out), *extra]))


def load(path: Path) -> x509.Certificate:
    return x509.load_pem_x509_certificate(path.read_bytes())


@pytest.fixture(scope="module")
def pki(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pki")
    assert run(out, "--san", "fog-server=10.0.0.2", "--san", "fog-server=fog.lan") == 0
    return out


def test_secrets_are_private(pki: Path) -> None:
    secret = [*pki.rglob("*-key.pem"), *pki.rglob("*.auth"), *pki.rglob("users.txt")]
    assert len(secret) > 10
    for path in secret:
        assert stat.S_IMODE(path.stat().st_mode) == 0o600, path
    for path in pki.rglob("*.pem"):
        if not path.name.endswith("-key.pem"):
            assert stat.S_IMODE(path.stat().st_mode) == 0o644, path


def test_certificates_chain_to_the_ca_with_names(pki: Path) -> None:
    ca = load(pki / "ca" / "ca.pem")
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    router = load(pki / "fog-server" / "tls" / "router.pem")
    router.verify_directly_issued_by(ca)
    cn = router.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value
    assert cn == "fog-server"
    sans = router.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert {"fog-server", "localhost", "fog.lan"} <= set(sans.get_values_for_type(x509.DNSName))
    ips = set(sans.get_values_for_type(x509.IPAddress))
    assert {ipaddress.ip_address("10.0.0.2"), ipaddress.ip_address("127.0.0.1")} <= ips
    for host, services in certs.ROLES.items():
        for service in services:
            client = load(pki / host / "tls" / f"{service}.pem")
            client.verify_directly_issued_by(ca)
            assert client.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value == service


def test_credentials_match_the_router_dictionaries(pki: Path) -> None:
    def entries(path: Path) -> dict[str, str]:
        return dict(line.split(":", 1) for line in path.read_text().splitlines())

    fog = entries(pki / "fog-server" / "users.txt")
    for user in ("gesture", "stabilizer", "operator"):
        assert entries(pki / "fog-server" / "credentials" / f"{user}.auth") == {user: fog[user]}
    # The other routers log in to the fog server with their router.auth.
    for host in ("camera-box", "radio-host"):
        login = entries(pki / host / "credentials" / "router.auth")
        assert login == {f"router-{host}": fog[f"router-{host}"]}
    assert "stabilizer" not in entries(pki / "camera-box" / "users.txt")
    assert len(set(fog.values())) == len(fog), "passwords are distinct"


def test_refuses_to_overwrite_unless_forced(pki: Path) -> None:
    before = (pki / "ca" / "ca.pem").read_bytes()
    assert run(pki) == 1
    assert (pki / "ca" / "ca.pem").read_bytes() == before


def test_force_reissues(tmp_path: Path) -> None:
    assert run(tmp_path, "--hosts", "radio-host") == 0
    before = (tmp_path / "ca" / "ca.pem").read_bytes()
    assert run(tmp_path, "--hosts", "radio-host", "--force") == 0
    assert (tmp_path / "ca" / "ca.pem").read_bytes() != before
    assert not (tmp_path / "fog-server").exists()


@pytest.mark.parametrize(
    "extra", [["--hosts", "toaster"], ["--san", "nowhere=1.2.3.4"], ["--san", "fog-server"]]
)
def test_bad_arguments_write_nothing(tmp_path: Path, extra: list[str]) -> None:
    assert run(tmp_path / "out", *extra) == 2
    assert not (tmp_path / "out").exists()
