"""Access control of the shipped router configs, against real routers in three processes.

The stabilizer publishes on the fog server, the radio listens on the radio host: a setpoint
crosses two routers and one mutual-TLS link, so every rule on its way is exercised.
"""

from __future__ import annotations

import pytest
import zenoh

from fogpilot.core.bus import AliveWatcher
from fogtest.clients import matched_publisher, wait_until
from fogtest.deployment import Deployment
from fogtest.secure import Inbox, subscriber

pytestmark = pytest.mark.slow
SETPOINT = "fogpilot/uav/cf1/setpoint"
CONTROL = "fogpilot/uav/cf1/control"
TIMEOUT_S = 10.0


def deliver(publisher: zenoh.Publisher, inbox: Inbox, marker: bytes) -> bool:
    """Put ``marker`` until it arrives: the first puts may race route propagation."""
    return wait_until(
        lambda: publisher.put(marker) is None and marker in inbox.payloads, TIMEOUT_S, 0.1
    )


def test_stabilizer_setpoints_reach_the_radio(deployment: Deployment) -> None:
    radio = deployment.session("radio-host", "radio")
    stabilizer = deployment.session("fog-server", "stabilizer")
    with subscriber(radio, SETPOINT) as inbox:
        publisher = stabilizer.declare_publisher(SETPOINT)
        assert deliver(publisher, inbox, b"from-stabilizer")
    assert set(inbox.keys) == {SETPOINT}


@pytest.mark.parametrize(
    ("host", "user"),
    [("fog-server", "gesture"), ("fog-server", "operator"), ("radio-host", "radio")],
)
def test_identity_without_the_right_cannot_put_setpoints(
    deployment: Deployment, host: str, user: str
) -> None:
    """Not on the concrete key, nor on wildcard keys that include it (default deny)."""
    radio = deployment.session("radio-host", "radio")
    intruder = deployment.session(host, user)
    stabilizer = deployment.session("fog-server", "stabilizer")
    forged = ["fogpilot/uav/cf1/setpoint", "fogpilot/uav/*/setpoint", "fogpilot/**"]
    with subscriber(radio, SETPOINT) as inbox:
        publisher = stabilizer.declare_publisher(SETPOINT)
        assert deliver(publisher, inbox, b"before")
        for _ in range(5):
            for key in forged:
                intruder.put(key, f"forged {user} {key}".encode())
        # Same path, sent after the forged ones: once it is in, they would be too.
        assert deliver(publisher, inbox, b"after")
    assert not [p for p in inbox.payloads if p.startswith(b"forged")], inbox.keys


def test_operator_can_always_stop(deployment: Deployment) -> None:
    """From the fog server and from the radio host itself (which works without the fog)."""
    radio = deployment.session("radio-host", "radio")
    with subscriber(radio, CONTROL) as inbox:
        for host in ("fog-server", "radio-host"):
            operator = deployment.session(host, "operator")
            publisher = matched_publisher(operator, CONTROL, TIMEOUT_S)
            assert deliver(publisher, inbox, f"stop from {host}".encode())


def test_control_is_operator_only(deployment: Deployment) -> None:
    radio = deployment.session("radio-host", "radio")
    operator = deployment.session("fog-server", "operator")
    with subscriber(radio, CONTROL) as inbox:
        publisher = matched_publisher(operator, CONTROL, TIMEOUT_S)
        assert deliver(publisher, inbox, b"first")
        for host, user in [("fog-server", "stabilizer"), ("camera-box", "camera")]:
            deployment.session(host, user).put(CONTROL, b"forged control")
        # The camera box is not a relay: even its operator's control is dropped at the fog.
        deployment.session("camera-box", "operator").put(CONTROL, b"forged via camera-box")
        assert deliver(publisher, inbox, b"second")
    assert not [p for p in inbox.payloads if p.startswith(b"forged")]


def test_services_declare_liveliness_and_stats(deployment: Deployment) -> None:
    """Own token and stats cross the routers; another service's token name does not."""
    radio = deployment.session("radio-host", "radio")
    watcher = AliveWatcher(deployment.session("fog-server", "operator"), "fogpilot")
    operator = deployment.session("fog-server", "operator")
    with subscriber(operator, "fogpilot/stats/**") as inbox:
        token = radio.liveliness().declare_token("fogpilot/alive/radio/r1")
        spoof = radio.liveliness().declare_token("fogpilot/alive/stabilizer/fake")
        assert watcher.wait_for(["fogpilot/alive/radio/r1"], TIMEOUT_S), watcher.alive()
        publisher = radio.declare_publisher("fogpilot/stats/radio/r1")
        assert deliver(publisher, inbox, b"stats")
        radio.put("fogpilot/stats/stabilizer/fake", b"forged stats")
        assert deliver(publisher, inbox, b"stats again")
        token.undeclare()
        assert watcher.wait_for(["fogpilot/alive/radio/r1"], TIMEOUT_S, gone=True)
        spoof.undeclare()
    assert "fogpilot/alive/stabilizer/fake" not in watcher.alive()
    assert b"forged stats" not in inbox.payloads


def test_camera_frames_and_tokens_cross_all_three_routers(deployment: Deployment) -> None:
    """camera-box -> fog-server (frames for the gesture service) -> radio-host (tokens)."""
    camera = deployment.session("camera-box", "camera")
    gesture = deployment.session("fog-server", "gesture")
    watcher = AliveWatcher(deployment.session("radio-host", "radio"), "fogpilot")
    token = camera.liveliness().declare_token("fogpilot/alive/camera/cam0")
    with subscriber(gesture, "fogpilot/cam/*/frame") as inbox:
        publisher = camera.declare_publisher("fogpilot/cam/cam0/frame")
        assert deliver(publisher, inbox, b"frame")
    assert watcher.wait_for(["fogpilot/alive/camera/cam0"], TIMEOUT_S), watcher.alive()
    token.undeclare()


def test_setpoints_do_not_leak_to_the_camera_box(deployment: Deployment) -> None:
    """Reads are granted per service too: the camera may not subscribe to setpoints."""
    camera = deployment.session("camera-box", "camera")
    radio = deployment.session("radio-host", "radio")
    stabilizer = deployment.session("fog-server", "stabilizer")
    with subscriber(camera, SETPOINT) as spy, subscriber(radio, SETPOINT) as inbox:
        publisher = stabilizer.declare_publisher(SETPOINT)
        assert deliver(publisher, inbox, b"secret")
        assert deliver(publisher, inbox, b"secret 2")
    assert spy.payloads == []
