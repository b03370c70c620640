from __future__ import annotations

from collections.abc import Iterator

import pytest

from fogtest.deployment import Deployment, start_deployment


@pytest.fixture(scope="session")
def deployment(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Deployment]:
    """The three secured routers, shared by the security tests (each opens its own clients)."""
    deployment = start_deployment(tmp_path_factory.mktemp("secure"))
    try:
        yield deployment
    finally:
        codes = deployment.close()
        assert all(code == 0 for code in codes.values()), codes
