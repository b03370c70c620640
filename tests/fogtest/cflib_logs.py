"""Log blocks through the real cflib client, for tests against the virtual Crazyflie."""

from __future__ import annotations

import queue
from typing import Any

Sample = tuple[int, dict[str, Any]]  # (firmware ms timestamp, values)


def stream(cf: Any, names: tuple[str, ...], period_ms: int = 10) -> queue.Queue[Sample]:
    """Start a log block of ``names``; its samples arrive in the returned queue."""
    from cflib.crazyflie.log import LogConfig

    samples: queue.Queue[Sample] = queue.Queue()
    config = LogConfig(name="test", period_in_ms=period_ms)
    for name in names:
        config.add_variable(name)
    config.data_received_cb.add_callback(lambda ts, data, _cfg: samples.put((ts, data)))
    cf.log.add_config(config)
    config.start()
    return samples
