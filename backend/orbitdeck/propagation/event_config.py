"""Which events a lunar propagation locates, packed into the model's ``extra`` array that the compiled
event function (``events.lunar_events``) reads; NumPy only."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class EventConfig:
    latitudes_deg: list[float] = field(default_factory=lambda: [0.0])
    poles: bool = True
    rotating_nodes_deg: list[float] = field(default_factory=list)
    impact_radius_km: float = 1737.4

    def extra(self) -> np.ndarray:
        lat = np.sin(np.radians(self.latitudes_deg))
        nodes = np.radians(self.rotating_nodes_deg)
        return np.concatenate([[len(lat)], lat, [1.0 if self.poles else 0.0, len(nodes)], nodes,
                               [self.impact_radius_km]]).astype(np.float64)

    def labels(self) -> list[tuple[str, float]]:
        out = [("latitude", x) for x in self.latitudes_deg]
        if self.poles:
            out.append(("pole", 90.0))
        out += [("rotating_node", x) for x in self.rotating_nodes_deg]
        out.append(("impact", 0.0))
        return out

    def terminal(self) -> np.ndarray:
        t = np.zeros(len(self.labels()), dtype=np.int64)
        t[-1] = 1
        return t

    def direction(self) -> np.ndarray:
        d = np.zeros(len(self.labels()), dtype=np.int64)
        d[-1] = -1
        return d
