"""A probe process for tests whose hosts sit in other network namespaces.

Runs inside a namespace (``ip netns exec NS python tests/fogtest/probe.py ...``), logs in as
the operator, optionally sends Control actions once the drone's link is up, and prints
every decoded message of the watched keys as one ``PROBE {json}`` line on stdout.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time
from pathlib import Path

import zenoh

from fogpilot.core.config import read_auth_file
from fogpilot.schemas import Control, LinkStatus, StabilizerState, Telemetry, decode, encode

TOPICS = {"state": StabilizerState, "link": LinkStatus, "telemetry": Telemetry}


def _config(endpoint: str, auth: Path) -> zenoh.Config:
    user, password = read_auth_file(auth)
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([endpoint]))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
    config.insert_json5("transport/auth/usrpwd/password", json.dumps(password))
    return config


def _open(config: zenoh.Config, stop: threading.Event) -> zenoh.Session | None:
    """The namespace's router may still be starting: retry until it answers."""
    while not stop.is_set():
        try:
            return zenoh.open(config)
        except zenoh.ZError:
            stop.wait(0.2)
    return None


def _emit(topic: str, payload: bytes, every: int, counts: dict[str, int]) -> None:
    counts[topic] = counts.get(topic, 0) + 1
    if (counts[topic] - 1) % every:
        return
    message = decode(payload, TOPICS[topic])
    line = json.dumps({"topic": topic, "t": time.monotonic(), **message.model_dump()})
    sys.stdout.write(f"PROBE {line}\n")
    sys.stdout.flush()


# Flight states that show an action was taken into account.
EFFECT = {"arm": {"armed", "takeoff", "flying"}, "takeoff": {"takeoff", "flying"}}


def _control(
    session: zenoh.Session,
    uav: str,
    actions: list[str],
    latest: dict[str, str],
    stop: threading.Event,
) -> None:
    """Send each action, again every second until the stabilizer's state shows its effect
    (a Control sent before the stabilizer's subscription reached this router is lost)."""
    publisher = session.declare_publisher(f"fogpilot/uav/{uav}/control")
    seq = 0
    for action in actions:
        while not stop.is_set():
            seq += 1
            height = 0.5 if action == "takeoff" else None
            message = Control(
                uav=uav,
                seq=seq,
                stamp_ns=time.time_ns(),
                action=action,  # type: ignore[arg-type]
                height=height,
                source="probe",
            )
            publisher.put(encode(message))
            sys.stdout.write(
                f"PROBE {json.dumps({'topic': 'sent', 'action': action, 't': time.monotonic()})}\n"
            )
            sys.stdout.flush()
            if action not in EFFECT or stop.wait(1.0) or latest.get("flight") in EFFECT[action]:
                break


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--connect", required=True)
    parser.add_argument("--auth-file", type=Path, required=True)
    parser.add_argument("--uav", default="cf1")
    parser.add_argument("--watch", default="link,state", help="topics of TOPICS")
    parser.add_argument("--control", default="", help="actions once connected, e.g. arm,takeoff")
    args = parser.parse_args()
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    counts: dict[str, int] = {}
    connected = threading.Event()
    latest: dict[str, str] = {}
    session = _open(_config(args.connect, args.auth_file), stop)
    if session is None:
        return 0
    with session:

        def handler(topic: str) -> object:
            def on_sample(sample: zenoh.Sample) -> None:
                payload = sample.payload.to_bytes()
                if topic == "link" and decode(payload, LinkStatus).state == "connected":
                    connected.set()
                if topic == "state":
                    latest["flight"] = decode(payload, StabilizerState).flight
                _emit(topic, sample.payload.to_bytes(), 10 if topic == "telemetry" else 1, counts)

            return on_sample

        subs = [
            session.declare_subscriber(f"fogpilot/uav/{args.uav}/{t}", handler(t))  # type: ignore[arg-type]
            for t in args.watch.split(",")
        ]
        actions = [a for a in args.control.split(",") if a]
        if actions:
            connected.wait()  # the test's timeout bounds this
            _control(session, args.uav, actions, latest, stop)
        stop.wait()
        for sub in subs:
            sub.undeclare()
    return 0


if __name__ == "__main__":
    sys.exit(main())
