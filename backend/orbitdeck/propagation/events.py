"""Event functions of a lunar propagation: latitude crossings, pole passages (latitude extrema),
rotating-frame node crossings and surface impact.

The configuration travels in the model's ``extra`` array:
``[n_lat, sin(lat_1..n), pole_flag, n_nodes, node_1..node_k (rad), impact_radius_km]``.
Components of g, in order: one per latitude (z/r − sin lat), the pole passage
(ż r² − z (r·ṙ) ∝ d(sin lat)/dt), one per node angle T (h_x cos T + h_y sin T, zero when the
rotating-frame node Ω_R = T or T + 180°; h = r × ṙ in the rotating frame), and impact (r − R).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from orbitdeck.propagation.event_config import EventConfig  # noqa: F401  (its former home)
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
