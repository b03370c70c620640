"""Scenario files: payload, wind, gusts, seed and link faults in one JSON document.

Example (every key optional; unknown keys are errors, so typos do not pass silently)::

    {
      "seed": 7,
      "start_z_m": 0.0,
      "payload": {"grams": 5, "x_mm": 21.2, "y_mm": -21.2, "z_mm": -5},
      "wind": {"mean_ms": 1.0, "sigma_ms": 0.3, "direction_deg": 90,
               "random_gusts": true, "gust_interval_s": 4,
               "gusts": [{"start_s": 5, "duration_s": 0.5, "amplitude_ms": 2,
                          "direction_deg": 0}]},
      "link": {"latency_ms": 10, "jitter_ms": 4, "loss": 0.02,
               "outages": [{"start_s": 10, "duration_s": 1.5}]}
    }

Payload coordinates: x forward, y left (front right is +x, -y), millimetres from the frame
centre. Wind direction: where the air blows toward, degrees CCW from world +x.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fogpilot.sim.link import LinkFaults, Outage
from fogpilot.sim.params import Payload
from fogpilot.sim.vehicle import VirtualCrazyflie
from fogpilot.sim.wind import Gust, WindConfig


@dataclass(frozen=True)
class Scenario:
    seed: int = 0
    start_z_m: float = 0.0
    payload: Payload | None = None
    wind: WindConfig = field(default_factory=WindConfig)
    link: LinkFaults = field(default_factory=LinkFaults)

    def vehicle(self) -> VirtualCrazyflie:
        """A fresh model of this scenario (the link faults belong to the server)."""
        return VirtualCrazyflie(
            payload=self.payload, wind=self.wind, seed=self.seed, start_z_m=self.start_z_m
        )


def _take(doc: dict[str, Any], allowed: set[str], where: str) -> dict[str, Any]:
    if not isinstance(doc, dict):
        raise ValueError(f"{where}: expected an object")
    unknown = set(doc) - allowed
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)}")
    return doc


def _payload(doc: dict[str, Any]) -> Payload:
    d = _take(doc, {"grams", "x_mm", "y_mm", "z_mm"}, "payload")
    return Payload(
        mass_kg=float(d.get("grams", 0.0)) / 1000.0,
        x_m=float(d.get("x_mm", 0.0)) / 1000.0,
        y_m=float(d.get("y_mm", 0.0)) / 1000.0,
        z_m=float(d.get("z_mm", -5.0)) / 1000.0,
    )


def _wind(doc: dict[str, Any]) -> WindConfig:
    d = _take(
        doc,
        {
            "mean_ms",
            "sigma_ms",
            "direction_deg",
            "random_gusts",
            "gust_interval_s",
            "gusts",
            "altitude_m",
        },
        "wind",
    )
    gusts = tuple(
        Gust(**_take(g, {"start_s", "duration_s", "amplitude_ms", "direction_deg"}, "wind.gusts[]"))
        for g in d.get("gusts", [])
    )
    sigma = d.get("sigma_ms")
    return WindConfig(
        mean_ms=float(d.get("mean_ms", 0.0)),
        sigma_ms=None if sigma is None else float(sigma),
        direction_deg=float(d.get("direction_deg", 0.0)),
        random_gusts=bool(d.get("random_gusts", False)),
        gust_interval_s=float(d.get("gust_interval_s", 4.0)),
        gusts=gusts,
        altitude_m=float(d.get("altitude_m", 1.0)),
    )


def _link(doc: dict[str, Any]) -> LinkFaults:
    d = _take(doc, {"latency_ms", "jitter_ms", "loss", "outages"}, "link")
    outages = tuple(
        Outage(**_take(o, {"start_s", "duration_s"}, "link.outages[]"))
        for o in d.get("outages", [])
    )
    return LinkFaults(
        latency_ms=float(d.get("latency_ms", 0.0)),
        jitter_ms=float(d.get("jitter_ms", 0.0)),
        loss=float(d.get("loss", 0.0)),
        outages=outages,
    )


def scenario_from_dict(doc: dict[str, Any]) -> Scenario:
    d = _take(doc, {"seed", "start_z_m", "payload", "wind", "link"}, "scenario")
    return Scenario(
        seed=int(d.get("seed", 0)),
        start_z_m=float(d.get("start_z_m", 0.0)),
        payload=_payload(d["payload"]) if "payload" in d else None,
        wind=_wind(d.get("wind", {})),
        link=_link(d.get("link", {})),
    )


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario JSON file; raises ValueError with the offending key on bad input."""
    with open(path, encoding="utf-8") as fh:
        return scenario_from_dict(json.load(fh))
