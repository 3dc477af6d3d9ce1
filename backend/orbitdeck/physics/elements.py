"""Osculating Keplerian elements ↔ Cartesian state about the Moon (thesis Appendix A).

Convention (robust, no NaN): angles from atan2 instead of the thesis' arccos + quadrant checks
(A.17-A.21; both give the same angles for non-degenerate orbits, tested). For an equatorial
orbit (sin i < 1e-12) the node is put on the x axis (Ω = 0); for a circular orbit (e < 1e-12)
periapsis is put at the node (ω = 0), so ν is then the argument of latitude. Angles in rad,
Ω, ω, ν in [0, 2π).
"""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi
_EPS = 1e-12


def elements_to_cartesian(a, e, i, raan, argp, nu, mu):
    """Position and velocity (eq A.1-A.10, perifocal form) — arrays broadcast; returns (r, v) (..., 3)."""
    a, e, i, raan, argp, nu = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a, e, i, raan, argp, nu)))
    p = a * (1.0 - e * e)
    r = p / (1.0 + e * np.cos(nu))
    cO, sO, cw, sw, ci, si = np.cos(raan), np.sin(raan), np.cos(argp), np.sin(argp), np.cos(i), np.sin(i)
    P = np.stack([cw * cO - sw * ci * sO, cw * sO + sw * ci * cO, sw * si], axis=-1)  # eq A.7
    Q = np.stack([-sw * cO - cw * ci * sO, -sw * sO + cw * ci * cO, cw * si], axis=-1)  # eq A.8
    cn, sn = np.cos(nu)[..., None], np.sin(nu)[..., None]
    rv = r[..., None] * (cn * P + sn * Q)
    vfac = np.sqrt(mu / p)[..., None]
    vv = vfac * (-sn * P + (e[..., None] + cn) * Q)
    return rv, vv


def cartesian_to_elements(r, v, mu):
    """Elements (a, e, i, Ω, ω, ν) of states (..., 3); see the module docstring for conventions."""
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    rn = np.linalg.norm(r, axis=-1)
    v2 = np.einsum("...i,...i", v, v)
    rv = np.einsum("...i,...i", r, v)
    h = np.cross(r, v)
    hn = np.linalg.norm(h, axis=-1)
    a = mu * rn / (2.0 * mu - rn * v2)  # eq A.13
    evec = ((v2 - mu / rn)[..., None] * r - rv[..., None] * v) / mu  # eq A.19
    e = np.linalg.norm(evec, axis=-1)
    hxy = np.hypot(h[..., 0], h[..., 1])
    i = np.arctan2(hxy, h[..., 2])  # eq A.18
    equatorial = hxy < _EPS * hn
    raan = np.where(equatorial, 0.0, np.arctan2(h[..., 0], -h[..., 1]))  # eq A.16-A.17
    # In-plane basis: p̂ toward the node (x axis if equatorial), q̂ = ĥ × p̂
    cO, sO = np.cos(raan), np.sin(raan)
    p_hat = np.stack([cO, sO, np.zeros_like(cO)], axis=-1)
    h_hat = h / hn[..., None]
    q_hat = np.cross(h_hat, p_hat)
    u = np.arctan2(np.einsum("...i,...i", r, q_hat), np.einsum("...i,...i", r, p_hat))  # argument of latitude
    circular = e < _EPS
    argp = np.where(circular, 0.0, np.arctan2(np.einsum("...i,...i", evec, q_hat), np.einsum("...i,...i", evec, p_hat)))
    nu = u - argp
    return (a, e, i, np.mod(raan, TWO_PI), np.mod(argp, TWO_PI), np.mod(nu, TWO_PI))


def periapsis_altitude_km(a, e, body_radius_km):
    """h_p = a(1 − e) − R (thesis §3.4 uses R = 1737.4 km)."""
    return np.asarray(a) * (1.0 - np.asarray(e)) - body_radius_km
