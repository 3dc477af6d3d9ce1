"""Sun-vector tracking orbit (paper §4.3): the chaser follows the Sun direction about a GEO target.

In-plane: the circle of eq 8 with alpha = x, beta = y, c = 0 and period one solar day, using
eq 13a-b (eq 9a-b simplified), gamma = sidereal/solar day = 0.99727. Out-of-plane: eq 10 with
k = 365.25 so that z oscillates between -A and +A, A = r tan(obliquity) (43.3 m for r = 100 m).
Start: local solar noon (chaser on +x) at minimum declination (z = -A, zdot = 0).

Note: eq 11 gives T_z = k T, with T the target's orbit period (one sidereal day for GEO), so
k = 365.25 makes T_z = 365.25 sidereal days = 364.25 solar days, a day short of a Julian year.
"""

from __future__ import annotations

import math

import numpy as np

from orbitdeck.formation.laws.axes import Axis, assemble
from orbitdeck.formation.laws.out_of_plane import lambda_squared, modified_z
from orbitdeck.formation.motion import Trajectory
from orbitdeck.physics.constants import OBLIQUITY_J2000_RAD

PAPER_GAMMA = 0.99727  # ratio of sidereal day to solar day (paper §4.3)
PAPER_K = 365.25  # days in the Julian year (paper §4.3)
JULIAN_YEAR_S = 365.25 * 86400.0


def default_z_amplitude(radius_m: float) -> float:
    """Out-of-plane half-range r tan(epsilon) [m] that keeps the chaser on the Sun line at the solstices."""
    return radius_m * math.tan(OBLIQUITY_J2000_RAD)


def sun_tracking_inplane_thrust(t: float, n: float, radius_m: float, gamma: float) -> np.ndarray:
    """Eq 13a-b: (a_x, a_y) [m/s^2]."""
    g = gamma
    ax = -n * n * radius_m * (g * g - 2 * g + 3) * math.cos(g * n * t)
    ay = -n * n * radius_m * g * (2 - g) * math.sin(g * n * t)
    return np.array([ax, ay])


def design_sun_tracking(n: float, radius_m: float, z_amplitude_m: float, gamma: float, k: float,
                        duration_s: float) -> Trajectory:
    g, w, n2, r = gamma, gamma * n, n * n, radius_m
    ax = Axis(0.0, 0.0, r, 0.0, w, 0.0, -n2 * r * (g * g - 2 * g + 3), 0.0)
    ay = Axis(0.0, 0.0, 0.0, -r, w, 0.0, 0.0, -n2 * r * g * (2 - g))
    az = modified_z(-z_amplitude_m, 0.0, n, k)
    lam2 = lambda_squared(n, k)

    def law(t, rr, v):
        axy = sun_tracking_inplane_thrust(t, n, radius_m, gamma)
        return np.array([axy[0], axy[1], lam2 * rr[2]])

    return Trajectory([assemble(0.0, duration_s, ax, ay, az, law, "sun-tracking")], n)


def sun_direction_rotating(t, n: float, year_s: float = JULIAN_YEAR_S,
                           obliquity_rad: float = OBLIQUITY_J2000_RAD) -> np.ndarray:
    """Unit Sun vector in the CW frame of an equatorial circular target orbit [N, 3].

    Model (beyond the paper's sinusoid): Earth on a circular heliocentric orbit of period
    ``year_s``; t = 0 at the winter solstice (ecliptic longitude 270 deg, declination -epsilon)
    and at local noon of the target (Sun on +x). Includes the obliquity part of the equation
    of time, which eq 13 (uniform gamma) and the sinusoidal z cannot follow exactly.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    lon = 1.5 * math.pi + 2.0 * math.pi * t / year_s
    ce, se = math.cos(obliquity_rad), math.sin(obliquity_rad)
    s = np.stack([np.cos(lon), ce * np.sin(lon), se * np.sin(lon)], axis=-1)
    theta = -0.5 * math.pi + n * t  # right ascension of the target
    ct, st = np.cos(theta), np.sin(theta)
    return np.stack([s[:, 0] * ct + s[:, 1] * st, -s[:, 0] * st + s[:, 1] * ct, s[:, 2]], axis=-1)


def tracking_error_deg(r_rel_m: np.ndarray, sun_dir: np.ndarray) -> np.ndarray:
    """Angle between the chaser's position seen from the target and the Sun direction [deg]."""
    u = r_rel_m / np.linalg.norm(r_rel_m, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(u * sun_dir, axis=1), -1.0, 1.0)))
