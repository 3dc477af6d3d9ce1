"""Clohessy-Wiltshire relative motion with thrust (paper eq 1a-c) and its ballistic solution (eq 2a-c).

Frame (paper Fig 1): x radial outward from the central body, y along-track, z along the target's
orbital angular momentum. Units m, s, rad.
"""

from __future__ import annotations

import math

import numpy as np

from orbitdeck.formation.motion import Segment


def cw_acceleration(n: float, r, v, a_thrust) -> np.ndarray:
    """Right-hand side of eq 1a-c: total relative acceleration [m/s^2]."""
    x, _, z = r
    vx, vy, _ = v
    return np.array(
        [3.0 * n * n * x + 2.0 * n * vy + a_thrust[0], -2.0 * n * vx + a_thrust[1], -n * n * z + a_thrust[2]]
    )


def ballistic_state(t, r0, v0, n: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq 2a-c (and their time derivatives): position and velocity at times t [s] for zero thrust."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x0, y0, z0 = r0
    vx0, vy0, vz0 = v0
    s, c = np.sin(n * t), np.cos(n * t)
    x = vx0 / n * s - (3 * x0 + 2 * vy0 / n) * c + (4 * x0 + 2 * vy0 / n)
    y = 2 * vx0 / n * c + (6 * x0 + 4 * vy0 / n) * s - (6 * n * x0 + 3 * vy0) * t - 2 * vx0 / n + y0
    z = z0 * c + vz0 / n * s
    vx = vx0 * c + (3 * n * x0 + 2 * vy0) * s
    vy = -2 * vx0 * s + (6 * n * x0 + 4 * vy0) * c - (6 * n * x0 + 3 * vy0)
    vz = -z0 * n * s + vz0 * c
    return np.stack([x, y, z], axis=-1), np.stack([vx, vy, vz], axis=-1)


def no_drift_ydot(x0: float, n: float) -> float:
    """Along-track velocity that removes the secular term of eq 2b: ydot0 = -2 n x0."""
    return -2.0 * n * x0


def along_track_drift_rate(x0: float, vy0: float, n: float) -> float:
    """Secular along-track rate of eq 2b, -(6 n x0 + 3 ydot0) [m/s]; zero iff the no-drift condition holds."""
    return -(6.0 * n * x0 + 3.0 * vy0)


def pco_initial_state(radius_m: float, phase_rad: float, n: float) -> tuple[np.ndarray, np.ndarray]:
    """Projected circular orbit (Vaddi 2003, paper §2): x = rho/2 sin(nt+phi), y = rho cos(nt+phi),
    z = rho sin(nt+phi), so y^2 + z^2 = rho^2 while the x-y motion stays the 2:1 ellipse."""
    rho, ph = radius_m, phase_rad
    r0 = np.array([0.5 * rho * math.sin(ph), rho * math.cos(ph), rho * math.sin(ph)])
    v0 = np.array([0.5 * rho * n * math.cos(ph), -rho * n * math.sin(ph), rho * n * math.cos(ph)])
    return r0, v0


def zero_thrust(t, r, v) -> np.ndarray:
    return np.zeros(3)


def ballistic_inplane_coefficients(r0, v0, n: float):
    """x and y coefficients (c, d, p, q) of eq 2a-b in the form of :class:`Segment`."""
    x0, y0 = r0[0], r0[1]
    vx0, vy0 = v0[0], v0[1]
    cx, dx, px, qx = 4 * x0 + 2 * vy0 / n, 0.0, -(3 * x0 + 2 * vy0 / n), vx0 / n
    cy, dy, py, qy = y0 - 2 * vx0 / n, -(6 * n * x0 + 3 * vy0), 2 * vx0 / n, 6 * x0 + 4 * vy0 / n
    return (cx, dx, px, qx), (cy, dy, py, qy)


def ballistic_segment(t_start: float, t_end: float, r0, v0, n: float, label: str = "ballistic") -> Segment:
    """Zero-thrust arc from (r0, v0) at t_start: eq 2a-c."""
    (cx, dx, px, qx), (cy, dy, py, qy) = ballistic_inplane_coefficients(r0, v0, n)
    return Segment.make(
        t_start, t_end,
        c=[cx, cy, 0.0], d=[dx, dy, 0.0], p=[px, py, r0[2]], q=[qx, qy, v0[2] / n], w=[n, n, n],
        acc_c=[0, 0, 0], acc_a=[0, 0, 0], acc_b=[0, 0, 0], law=zero_thrust, label=label,
    )
