"""Event functions of a lunar propagation: latitude crossings, pole passages (latitude extrema),
rotating-frame node crossings and surface impact.

The configuration travels in the model's ``extra`` array:
``[n_lat, sin(lat_1..n), pole_flag, n_nodes, node_1..node_k (rad), impact_radius_km]``.
Components of g, in order: one per latitude (z/r − sin lat), the pole passage
(ż r² − z (r·ṙ) ∝ d(sin lat)/dt), one per node angle T (h_x cos T + h_y sin T, zero when the
rotating-frame node Ω_R = T or T + 180°; h = r × ṙ in the rotating frame), and impact (r − R).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np

from orbitdeck.propagation.integrator import EVENT_SIG


@nb.njit(EVENT_SIG, cache=True)
def lunar_events(t, y, m, g):
    ex = m[5]
    x, yy, z = y[0], y[1], y[2]
    vx, vy, vz = y[3], y[4], y[5]
    r2 = x * x + yy * yy + z * z
    r = np.sqrt(r2)
    k = 0
    n_lat = int(ex[0])
    for j in range(n_lat):
        g[k] = z / r - ex[1 + j]
        k += 1
    p = 1 + n_lat
    if ex[p] != 0.0:
        g[k] = vz * r2 - z * (x * vx + yy * vy + z * vz)
        k += 1
    n_nodes = int(ex[p + 1])
    hx = yy * vz - z * vy
    hy = z * vx - x * vz
    for j in range(n_nodes):
        T = ex[p + 2 + j]
        g[k] = hx * np.cos(T) + hy * np.sin(T)
        k += 1
    g[k] = r - ex[p + 2 + n_nodes]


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
