"""Will the thruster run in a Controller B window? The light along the predicted path (issue 16 §4).

The scheduler plans a B window from the osculating two-body orbit at the window's start (``scheduler``); here the
same two-body path is sampled across the window and the power factor φ (``control.power``) evaluated on it: a
window whose mean φ is below ``DARK_MEAN`` is one where the thruster cannot run (the Moon's shadow), so B is not
planned there (the scheduler moves the correction to the next lit crossing and says so).
"""

from __future__ import annotations

from math import atan2, cos, sin, sqrt

import numpy as np

from orbitdeck.control.power import power_factor
from orbitdeck.physics.elements import cartesian_to_elements, elements_to_cartesian

DARK_MEAN = 0.05      # mean power factor below which a window is dark
SAMPLES = 9


def _kepler_E(M, e):
    E = M if e < 0.8 else np.pi
    for _ in range(30):
        E -= (E - e * sin(E) - M) / (1.0 - e * cos(E))
    return E


def window_power_factor(m, cp, t0: float, t1: float, x_rot: np.ndarray, mu: float, omega_m: float) -> float:
    """Mean φ over [t0, t1] on the two-body path of the rotating-frame state x_rot at t0."""
    r = np.asarray(x_rot[:3], dtype=float)
    v = np.array([x_rot[3] - omega_m * x_rot[1], x_rot[4] + omega_m * x_rot[0], x_rot[5]])
    a, e, i, raan, argp, nu = (float(q) for q in cartesian_to_elements(r, v, mu))
    n = sqrt(mu / a**3)
    E0 = 2.0 * atan2(sqrt(1 - e) * sin(nu / 2), sqrt(1 + e) * cos(nu / 2))
    M0 = E0 - e * sin(E0)
    phis = []
    for tk in np.linspace(t0, t1, SAMPLES):
        E = _kepler_E(M0 + n * (tk - t0), e)
        nuk = 2.0 * atan2(sqrt(1 + e) * sin(E / 2), sqrt(1 - e) * cos(E / 2))
        rk, vk = elements_to_cartesian(a, e, i, raan, argp, nuk, mu)
        ang = -omega_m * (tk - t0)                     # axes of t0 → rotating axes at tk
        c, s = cos(ang), sin(ang)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        rr, vi = R @ rk, R @ vk
        y = np.concatenate([rr, vi - np.cross([0.0, 0.0, omega_m], rr)])
        phis.append(power_factor(float(tk), np.ascontiguousarray(y), m, cp))
    return float(np.mean(phis))
