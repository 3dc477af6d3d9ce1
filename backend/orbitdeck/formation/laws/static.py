"""Static formations (paper §3): artificial equilibria held by constant thrust.

Eq 4a-c: a_x = -3 n^2 x, a_y = 0, a_z = n^2 z cancel the CW terms of eq 1 at rest.
"""

from __future__ import annotations

import numpy as np

from orbitdeck.formation.laws.axes import assemble, held
from orbitdeck.formation.motion import Trajectory


def static_thrust(n: float, r) -> np.ndarray:
    """Eq 4a-c: thrust acceleration [m/s^2] that holds the chaser at rest at r [m] (r[i] may be arrays)."""
    x, z = np.asarray(r[0], dtype=float), np.asarray(r[2], dtype=float)
    return np.array([-3.0 * n * n * x, np.zeros_like(x), n * n * z])


def static_thrust_magnitude(n: float, r) -> float:
    return float(np.linalg.norm(static_thrust(n, r)))


def design_static(n: float, position_m, duration_s: float) -> Trajectory:
    x, y, z = (float(v) for v in position_m)
    a = static_thrust(n, position_m)

    def law(t, r, v):
        return static_thrust(n, r)

    seg = assemble(0.0, duration_s, held(x, a[0]), held(y, 0.0), held(z, a[2]), law, "static")
    return Trajectory([seg], n)


def reachable_ellipse(n: float, accel_ms2: float, phi) -> tuple[np.ndarray, np.ndarray]:
    """Positions (x, z) [m] held with thrust magnitude |a| (Fig 3): (3 n^2 x)^2 + (n^2 z)^2 = |a|^2,
    the same for every y (a_y = 0), so the surface is an elliptic cylinder along y."""
    phi = np.asarray(phi, dtype=float)
    return accel_ms2 / (3.0 * n * n) * np.cos(phi), accel_ms2 / (n * n) * np.sin(phi)
