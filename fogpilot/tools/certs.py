"""Create the certificate authority, certificates and Zenoh credentials of a deployment.

fogpilot's hosts (camera box, fog server, radio host) each run one Zenoh router. The
routers talk to each other over TLS with *mutual* authentication: each side presents a
certificate signed by the deployment's own CA and checks the other's against it, so a
machine without a certificate from this CA cannot join. On top of TLS every Zenoh session
(router to router, service to its local router) logs in with a user name and password
(Zenoh ``usrpwd`` authentication), and the routers' access-control lists grant rights by
that user name (services) or by certificate common name (routers). See deploy/README.md.

What is written under ``--out DIR``::

    DIR/ca/ca.pem, ca-key.pem          the CA; keep ca-key.pem offline, it is never installed
    DIR/<host>/tls/ca.pem              copy of the CA certificate (trust anchor)
    DIR/<host>/tls/router.pem, -key    the host router's certificate (CN = host name,
                                       SAN = host name, localhost, 127.0.0.1 and --san values)
    DIR/<host>/tls/<svc>.pem, -key     a client certificate per service of the host (CN = svc)
    DIR/<host>/users.txt               the router's usrpwd dictionary (USER:PASSWORD lines)
    DIR/<host>/credentials/<svc>.auth  one USER:PASSWORD line per service (--auth-file),
                                       plus operator.auth (the CLI) and router.auth

``DIR/<host>/`` is what gets copied to ``/etc/fogpilot/`` on that host. Private keys,
dictionaries and credential files are created 0600. The command refuses to overwrite an
existing file unless ``--force``; running it twice leaves the first result untouched.

examples:
  fogpilot certs --out ./pki --hosts camera-box,fog-server,radio-host \\
      --san fog-server=10.0.0.2 --san fog-server=fog.lan --san radio-host=10.0.1.2
  fogpilot certs --out ./pki --hosts fog-server --force     # re-issue everything
"""

from __future__ import annotations

import argparse
import datetime
import ipaddress
import os
import secrets
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

# Host role -> the Zenoh users of the services running there. ``operator`` is the CLI /
# ground-station identity (the only one allowed to put ``control``); the sim needs none,
# it speaks CRTP over UDP only.
ROLES: dict[str, tuple[str, ...]] = {
    "camera-box": ("camera",),
    "fog-server": ("gesture", "stabilizer", "operator"),
    "radio-host": ("radio",),
}
DEFAULT_DAYS = 825
_CA_DAYS = 3650

Key = ec.EllipticCurvePrivateKey


@dataclass(frozen=True)
class Issued:
    """One certificate and its private key."""

    cert: x509.Certificate
    key: Key


def router_user(host: str) -> str:
    """Zenoh user name a host's router logs in with when it connects to another router."""
    return f"router-{host}"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.description = __doc__
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument(
        "--hosts",
        default=",".join(ROLES),
        help=f"comma-separated host roles (default: all: {','.join(ROLES)})",
    )
    parser.add_argument(
        "--san",
        action="append",
        default=[],
        metavar="HOST=NAME_OR_IP",
        help="extra subject alternative name of a host router certificate, repeatable: "
        "an IP address or a DNS name other routers use to reach HOST",
    )
    parser.add_argument("--days", type=int, default=DEFAULT_DAYS, help="leaf validity (days)")
    parser.add_argument("--force", action="store_true", help="overwrite existing files")


def _name(common_name: str) -> x509.Name:
    return x509.Name(
        [
            x509.NameAttribute(NameOID.ORGANIZATION_NAME, "fogpilot"),
            x509.NameAttribute(NameOID.COMMON_NAME, common_name),
        ]
    )


def _builder(subject: x509.Name, issuer: x509.Name, key: Key, days: int) -> x509.CertificateBuilder:
    now = datetime.datetime.now(datetime.UTC)
    return (
        x509.CertificateBuilder()
        .subject_name(subject)
        .issuer_name(issuer)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=days))
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), False)
    )


def make_ca(common_name: str = "fogpilot CA", days: int = _CA_DAYS) -> Issued:
    """A self-signed CA that may sign leaf certificates only (path length 0)."""
    key = ec.generate_private_key(ec.SECP256R1())
    cert = (
        _builder(_name(common_name), _name(common_name), key, days)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(
            x509.KeyUsage(
                digital_signature=True,
                key_cert_sign=True,
                crl_sign=True,
                content_commitment=False,
                key_encipherment=False,
                data_encipherment=False,
                key_agreement=False,
                encipher_only=False,
                decipher_only=False,
            ),
            critical=True,
        )
        .sign(key, hashes.SHA256())
    )
    return Issued(cert, key)


def _general_names(names: Iterable[str]) -> list[x509.GeneralName]:
    result: list[x509.GeneralName] = []
    for name in dict.fromkeys(names):  # ordered, without duplicates
        try:
            result.append(x509.IPAddress(ipaddress.ip_address(name)))
        except ValueError:
            result.append(x509.DNSName(name))
    return result


def issue(ca: Issued, common_name: str, sans: Iterable[str], days: int = DEFAULT_DAYS) -> Issued:
    """A leaf certificate usable both as TLS server and TLS client (routers are both)."""
    key = ec.generate_private_key(ec.SECP256R1())
    cert = (
        _builder(_name(common_name), ca.cert.subject, key, days)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(
            x509.KeyUsage(
                digital_signature=True,
                key_cert_sign=False,
                crl_sign=False,
                content_commitment=False,
                key_encipherment=False,
                data_encipherment=False,
                key_agreement=True,
                encipher_only=False,
                decipher_only=False,
            ),
            critical=True,
        )
        .add_extension(
            x509.ExtendedKeyUsage(
                [ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]
            ),
            critical=False,
        )
        .add_extension(x509.SubjectAlternativeName(_general_names(sans)), critical=False)
        .add_extension(
            x509.AuthorityKeyIdentifier.from_issuer_public_key(ca.key.public_key()), False
        )
        .sign(ca.key, hashes.SHA256())
    )
    return Issued(cert, key)


def cert_pem(issued: Issued) -> bytes:
    return issued.cert.public_bytes(serialization.Encoding.PEM)


def key_pem(issued: Issued) -> bytes:
    # PKCS#8, unencrypted: the router reads it unattended at boot; the file mode protects it.
    return issued.key.private_bytes(
        serialization.Encoding.PEM,
        serialization.PrivateFormat.PKCS8,
        serialization.NoEncryption(),
    )


def parse_sans(items: Iterable[str], hosts: Iterable[str]) -> dict[str, list[str]]:
    """``["fog-server=10.0.0.2"]`` -> ``{"fog-server": ["10.0.0.2"]}``, hosts checked."""
    known = set(hosts)
    sans: dict[str, list[str]] = {host: [] for host in known}
    for item in items:
        host, sep, value = item.partition("=")
        if not sep or not value:
            raise ValueError(f"--san {item!r}: expected HOST=NAME_OR_IP")
        if host not in known:
            raise ValueError(f"--san {item!r}: {host} is not one of --hosts")
        sans[host].append(value)
    return sans


def parse_hosts(text: str) -> list[str]:
    hosts = [h.strip() for h in text.split(",") if h.strip()]
    unknown = [h for h in hosts if h not in ROLES]
    if unknown or not hosts:
        raise ValueError(f"unknown host role(s) {unknown}: choose from {', '.join(ROLES)}")
    return hosts


def host_users(host: str, hosts: Iterable[str]) -> list[str]:
    """Users the router of ``host`` accepts: its services, the operator, the other routers."""
    users = [*ROLES[host], "operator", *(router_user(h) for h in hosts if h != host)]
    return list(dict.fromkeys(users))


def plan(
    hosts: list[str], sans: dict[str, list[str]], days: int, ca: Issued
) -> dict[Path, tuple[bytes, int]]:
    """Every file to write, relative to the output directory: content and mode."""
    files: dict[Path, tuple[bytes, int]] = {}
    passwords = {u: secrets.token_urlsafe(24) for h in hosts for u in host_users(h, hosts)}
    passwords.update({router_user(h): secrets.token_urlsafe(24) for h in hosts})
    for host in hosts:
        base = Path(host)
        files[base / "tls" / "ca.pem"] = (cert_pem(ca), 0o644)
        router = issue(ca, host, [host, "localhost", "127.0.0.1", *sans[host]], days)
        files[base / "tls" / "router.pem"] = (cert_pem(router), 0o644)
        files[base / "tls" / "router-key.pem"] = (key_pem(router), 0o600)
        for service in ROLES[host]:
            client = issue(ca, service, [service], days)
            files[base / "tls" / f"{service}.pem"] = (cert_pem(client), 0o644)
            files[base / "tls" / f"{service}-key.pem"] = (key_pem(client), 0o600)
        for user in dict.fromkeys((*ROLES[host], "operator", router_user(host))):
            name = "router" if user == router_user(host) else user
            line = f"{user}:{passwords[user]}\n".encode()
            files[base / "credentials" / f"{name}.auth"] = (line, 0o600)
        lines = "".join(f"{u}:{passwords[u]}\n" for u in host_users(host, hosts))
        files[base / "users.txt"] = (lines.encode(), 0o600)
    return files


def _write(path: Path, data: bytes, mode: int) -> None:
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o755)
    # Created with its final mode: a key is never readable by others, not even briefly.
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, mode)
    with os.fdopen(fd, "wb") as handle:
        handle.write(data)
    os.chmod(path, mode)


def run(args: argparse.Namespace) -> int:
    try:
        hosts = parse_hosts(args.hosts)
        sans = parse_sans(args.san, hosts)
    except ValueError as exc:
        print(f"fogpilot certs: {exc}")
        return 2
    out: Path = args.out
    ca = make_ca()
    files = {
        Path("ca") / "ca.pem": (cert_pem(ca), 0o644),
        Path("ca") / "ca-key.pem": (key_pem(ca), 0o600),
    }
    files.update(plan(hosts, sans, args.days, ca))
    existing = sorted(str(out / p) for p in files if (out / p).exists())
    if existing and not args.force:
        print("fogpilot certs: refusing to overwrite (use --force):\n  " + "\n  ".join(existing))
        return 1
    for relative, (data, mode) in files.items():
        _write(out / relative, data, mode)
    print(f"wrote {len(files)} files under {out}; install {out}/<host>/ as /etc/fogpilot/")
    print(f"keep {out / 'ca' / 'ca-key.pem'} offline")
    return 0
