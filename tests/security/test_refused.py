"""Who cannot even open a session: no or wrong credentials, no or a foreign certificate."""

from __future__ import annotations

from pathlib import Path

import pytest
import zenoh

from fogtest.deployment import Deployment
from fogtest.secure import client_config, make_pki, password_of, tls_client_files

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def foreign_pki(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete PKI of another deployment: valid-looking, signed by the wrong CA."""
    return make_pki(tmp_path_factory.mktemp("foreign"))


def refused(config: zenoh.Config) -> bool:
    try:
        session = zenoh.open(config)
    except zenoh.ZError:
        return True
    session.close()
    return False


def test_a_valid_login_opens(deployment: Deployment) -> None:
    """The control case for the refusals below."""
    pki = deployment.pki
    local = client_config(
        deployment.local["fog-server"],
        user="operator",
        password=password_of(pki, "fog-server", "operator"),
    )
    assert not refused(local)
    remote = client_config(
        deployment.fog_tls,
        user="operator",
        password=password_of(pki, "fog-server", "operator"),
        tls=tls_client_files(pki, "fog-server", "operator"),
    )
    assert not refused(remote)


@pytest.mark.parametrize("host", ["camera-box", "fog-server", "radio-host"])
def test_no_or_wrong_credentials_are_refused(deployment: Deployment, host: str) -> None:
    endpoint = deployment.local[host]
    assert refused(client_config(endpoint))
    assert refused(client_config(endpoint, user="operator", password="guess"))
    assert refused(client_config(endpoint, user="intruder", password="intruder"))


def test_tls_needs_our_certificate_and_a_password(
    deployment: Deployment, foreign_pki: Path
) -> None:
    pki = deployment.pki
    password = password_of(pki, "fog-server", "operator")
    ours = tls_client_files(pki, "fog-server", "operator")
    no_cert = {"root_ca_certificate": ours["root_ca_certificate"], "enable_mtls": True}
    foreign_cert = {
        **tls_client_files(foreign_pki, "fog-server", "operator"),
        "root_ca_certificate": ours["root_ca_certificate"],
    }
    foreign_all = tls_client_files(foreign_pki, "fog-server", "operator")
    endpoint = deployment.fog_tls
    assert refused(client_config(endpoint, user="operator", password=password, tls=no_cert))
    assert refused(client_config(endpoint, user="operator", password=password, tls=foreign_cert))
    assert refused(client_config(endpoint, user="operator", password=password, tls=foreign_all))
    assert refused(client_config(endpoint, tls=ours))


def test_a_router_of_another_deployment_cannot_join(
    deployment: Deployment, foreign_pki: Path
) -> None:
    """A foreign radio-host router (its own CA) presents its router certificate: refused."""
    config = client_config(
        deployment.fog_tls,
        user="router-radio-host",
        password=password_of(deployment.pki, "radio-host", "router-radio-host"),
        tls={
            **tls_client_files(foreign_pki, "radio-host", "router"),
        },
    )
    assert refused(config)
