"""Record every message on a key expression to an MCAP flight log.

Each sample is validated as the message its key carries (the same decode() as every
service); samples that fail are counted and left out. Frames are included unless
``--no-frames`` (they dominate the file size: about 1.5 MB/s at 30 fps).

examples:
  fogpilot record --out flight.mcap
  fogpilot record --out flight.mcap 'fogpilot/uav/cf1/**' --seconds 60
  fogpilot plot flight.mcap --out flight.png
"""

from __future__ import annotations

import argparse
import queue
import time
from pathlib import Path

import zenoh

from fogpilot.core.bus import topic_of
from fogpilot.core.config import add_bus_arguments, bus_options, default_instance
from fogpilot.core.runtime import Service, run_service
from fogpilot.schemas import DecodeError, Message
from fogpilot.schemas.keys import has_wildcard
from fogpilot.tools.flightlog import FlightLogWriter
from fogpilot.tools.render import decode_for_key


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "keyexpr", nargs="?", default="fogpilot/**", help="what to record (default: fogpilot/**)"
    )
    parser.add_argument("--out", type=Path, required=True, help="MCAP file to write")
    parser.add_argument("--no-frames", action="store_true", help="leave camera frames out")
    parser.add_argument("--seconds", type=float, default=0.0, help="stop after S seconds")
    add_bus_arguments(parser)


class Recorder:
    """Decodes samples on the Zenoh thread, writes them on the recorder's own thread."""

    def __init__(self, service: Service, frames: bool) -> None:
        self.service = service
        self.frames = frames
        self.queue: queue.Queue[tuple[str, Message, int]] = queue.Queue(maxsize=10_000)

    def on_sample(self, sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        if not self.frames and key.endswith(("/frame", "/preview")):
            return
        stats = self.service.bus.stats
        topic = topic_of(key)
        stats.received(topic)
        try:
            if has_wildcard(key):
                raise DecodeError(topic, "put on a wildcard key")
            message = decode_for_key(key, sample.payload.to_bytes(), self.service.keys.prefix)
        except DecodeError:
            stats.rejected(topic)
            return
        if message is None:
            return
        try:
            self.queue.put_nowait((key, message, time.time_ns()))
        except queue.Full:  # the disk cannot keep up: shed rather than stall Zenoh
            stats.dropped(topic)

    def drain(self, writer: FlightLogWriter, timeout: float) -> None:
        """Write what is queued, waiting up to ``timeout`` s for the first message."""
        try:
            item = self.queue.get(timeout=timeout) if timeout > 0 else self.queue.get_nowait()
        except queue.Empty:
            return
        while True:
            key, message, log_time = item
            writer.write(key, message, log_time)
            self.service.bus.stats.published("recorded")
            try:
                item = self.queue.get_nowait()
            except queue.Empty:
                return


def run(args: argparse.Namespace) -> int:
    opts = bus_options(args)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    deadline = time.monotonic() + args.seconds if args.seconds > 0 else None

    def body(service: Service) -> None:
        recorder = Recorder(service, frames=not args.no_frames)
        with open(args.out, "wb") as stream:
            writer = FlightLogWriter(stream)
            subscriber = service.bus.session.declare_subscriber(args.keyexpr, recorder.on_sample)
            service.ready()
            service.log.info("recording %s to %s", args.keyexpr, args.out)
            while not service.stop.is_set():
                if deadline is not None and time.monotonic() >= deadline:
                    break
                recorder.drain(writer, 0.2)
                service.heartbeat()
            subscriber.undeclare()
            recorder.drain(writer, 0.0)
            writer.close()
        service.log.info("wrote %d messages to %s", writer.count, args.out)

    return run_service("record", opts, body, instance=opts.instance or default_instance("rec"))
