"""Forced circular relative orbits (paper §4.1).

Single-axis law, eq 7: a_x = -3 n^2 x turns eq 1a-b into xdd = 2 n yd, ydd = -2 n xd, so the
in-plane velocity turns at 2n: every in-plane motion becomes a clockwise circle of period T/2.

General law, eq 8-9: the circle r(theta) = c + r cos(theta) alpha + r sin(theta) beta with
theta = -gamma n t (alpha, beta orthonormal) is produced by the open-loop command eq 9a-c.
"""

from __future__ import annotations

import math

import numpy as np

from orbitdeck.formation.laws.axes import Axis, assemble, ballistic_z
from orbitdeck.formation.motion import Trajectory


def single_axis_thrust(n: float, r) -> np.ndarray:
    """Eq 7: a = (-3 n^2 x, 0, 0)."""
    return np.array([-3.0 * n * n * r[0], 0.0, 0.0])


def single_axis_inplane(r0, v0, n: float) -> tuple[Axis, Axis]:
    """Closed form of xdd = 2 n yd, ydd = -2 n xd: x + i y = xi0 + (i u0 / 2n)(exp(-2int) - 1), u0 = xd0 + i yd0.
    Thrust a_x = -3 n^2 x(t) carries the same frequency 2n."""
    x0, y0 = float(r0[0]), float(r0[1])
    vx0, vy0 = float(v0[0]), float(v0[1])
    w = 2.0 * n
    cx, px, qx = x0 + vy0 / w, -vy0 / w, vx0 / w
    cy, py, qy = y0 - vx0 / w, vx0 / w, vy0 / w
    k = -3.0 * n * n
    return Axis(cx, 0.0, px, qx, w, k * cx, k * px, k * qx), Axis(cy, 0.0, py, qy, w)


def design_single_axis(n: float, r0, v0, duration_s: float) -> Trajectory:
    ax, ay = single_axis_inplane(r0, v0, n)
    az = ballistic_z(float(r0[2]), float(v0[2]), n)

    def law(t, r, v):
        return single_axis_thrust(n, r)

    return Trajectory([assemble(0.0, duration_s, ax, ay, az, law, "forced-circular single-axis")], n)


def single_axis_circle_start(n: float, centre_m, radius_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Initial state on the single-axis circle of given centre (x-y plane) and radius, at +x from the centre."""
    r0 = np.array([centre_m[0] + radius_m, centre_m[1], centre_m[2]])
    v0 = np.array([0.0, -2.0 * n * radius_m, 0.0])
    return r0, v0


def circle_state(t, n: float, centre, radius: float, alpha, beta, gamma: float):
    """Eq 8a-c with theta = -gamma n t: position and velocity on the circle."""
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    th = gamma * n * t
    c, al, be = (np.asarray(v, dtype=float) for v in (centre, alpha, beta))
    r = c + radius * np.cos(th) * al - radius * np.sin(th) * be
    v = -radius * gamma * n * (np.sin(th) * al + np.cos(th) * be)
    return r, v


def general_circle_thrust(t: float, n: float, centre, radius: float, alpha, beta, gamma: float) -> np.ndarray:
    """Eq 9a-c: open-loop thrust acceleration [m/s^2] for the general forced circle."""
    c1, _, c3 = centre
    a1, a2, a3 = alpha
    b1, b2, b3 = beta
    r, g = radius, gamma
    cs, sn = math.cos(g * n * t), math.sin(g * n * t)
    ax = n * n * (-r * (a1 * (g * g + 3) - 2 * b2 * g) * cs + r * (2 * a2 * g + b1 * (g * g + 3)) * sn - 3 * c1)
    ay = -n * n * r * g * ((2 * a1 - b2 * g) * sn + (a2 * g + 2 * b1) * cs)
    az = n * n * (-a3 * r * (g * g - 1) * cs + b3 * r * (g * g - 1) * sn + c3)
    return np.array([ax, ay, az])


def general_circle_axes(n: float, centre, radius: float, alpha, beta, gamma: float) -> tuple[Axis, Axis, Axis]:
    """Eq 8 position coefficients and eq 9 thrust coefficients per axis (frequency gamma n)."""
    c1, c2, c3 = (float(v) for v in centre)
    a1, a2, a3 = (float(v) for v in alpha)
    b1, b2, b3 = (float(v) for v in beta)
    r, g, w, n2 = radius, gamma, gamma * n, n * n
    ax = Axis(c1, 0.0, r * a1, -r * b1, w,
              -3 * n2 * c1, -n2 * r * (a1 * (g * g + 3) - 2 * b2 * g), n2 * r * (2 * a2 * g + b1 * (g * g + 3)))
    ay = Axis(c2, 0.0, r * a2, -r * b2, w, 0.0, -n2 * r * g * (a2 * g + 2 * b1), -n2 * r * g * (2 * a1 - b2 * g))
    az = Axis(c3, 0.0, r * a3, -r * b3, w, n2 * c3, -n2 * a3 * r * (g * g - 1), n2 * b3 * r * (g * g - 1))
    return ax, ay, az


def design_general_circle(n: float, centre, radius: float, alpha, beta, gamma: float, duration_s: float) -> Trajectory:
    ax, ay, az = general_circle_axes(n, centre, radius, alpha, beta, gamma)

    def law(t, r, v):
        return general_circle_thrust(t, n, centre, radius, alpha, beta, gamma)

    return Trajectory([assemble(0.0, duration_s, ax, ay, az, law, "forced-circular general")], n)
