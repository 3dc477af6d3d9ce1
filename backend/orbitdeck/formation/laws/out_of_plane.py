"""Modified out-of-plane motion (paper §4.2).

Eq 10-12: a_z = lambda^2 z with lambda^2 = n^2 (1 - 1/k^2) turns eq 1c into zdd = -(n/k)^2 z,
an oscillator of period k T. For k < 1, lambda^2 < 0: the thrust points towards the plane
(its sign flips relative to k > 1). The x-y motion is untouched, so it combines with any
in-plane law (here ballistic eq 2 or the single-axis circle eq 7).
"""

from __future__ import annotations

import numpy as np

from orbitdeck.formation.cw import zero_thrust
from orbitdeck.formation.laws.axes import Axis, assemble, ballistic_inplane
from orbitdeck.formation.laws.circular import single_axis_inplane, single_axis_thrust
from orbitdeck.formation.motion import Trajectory


def lambda_squared(n: float, k: float) -> float:
    """Eq 11 squared: lambda^2 = n^2 (1 - 1/k^2) [1/s^2] (negative for k < 1)."""
    return n * n * (1.0 - 1.0 / (k * k))


def out_of_plane_thrust(n: float, k: float, z: float) -> float:
    """Eq 10: a_z = lambda^2 z [m/s^2]."""
    return lambda_squared(n, k) * z


def modified_z(z0: float, vz0: float, n: float, k: float) -> Axis:
    """Solution of eq 12, zdd = -(n/k)^2 z, with its thrust eq 10 (same frequency n/k)."""
    w = n / k
    lam2 = lambda_squared(n, k)
    p, q = z0, vz0 / w
    return Axis(0.0, 0.0, p, q, w, 0.0, lam2 * p, lam2 * q)


IN_PLANE_LAWS = {
    "ballistic": (ballistic_inplane, zero_thrust),
    "single-axis-circular": (single_axis_inplane, lambda n: (lambda t, r, v: single_axis_thrust(n, r))),
}


def design_modified_out_of_plane(n: float, r0, v0, k: float, duration_s: float, in_plane: str = "ballistic") -> Trajectory:
    inplane_axes, inplane_law = IN_PLANE_LAWS[in_plane]
    ax, ay = inplane_axes(r0, v0, n)
    az = modified_z(float(r0[2]), float(v0[2]), n, k)
    lam2 = lambda_squared(n, k)
    xy_law = zero_thrust if in_plane == "ballistic" else inplane_law(n)

    def law(t, r, v):
        a = np.array(xy_law(t, r, v), dtype=float)
        a[2] = lam2 * r[2]
        return a

    return Trajectory([assemble(0.0, duration_s, ax, ay, az, law, f"modified out-of-plane k={k:g}")], n)
