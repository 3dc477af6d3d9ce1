"""Low-precision analytic Moon and Sun series (Montenbruck & Gill, *Satellite Orbits*, §3.3.2).

The thesis (§3.2) uses Escobal's and JPL QUICK's series without printing them; this published
series is of the same kind. Stated accuracy: Sun ~0.1-1′ in longitude; Moon a few arc-minutes
in longitude/latitude and ~500 km in distance (measured against DE421 in
tests/physics/test_ephemeris.py). Coordinates refer to the mean ecliptic and equinox of J2000
and are returned in ICRF (rotated by the J2000 obliquity).
"""

from __future__ import annotations

import numpy as np

from orbitdeck.physics.constants import DAYS_PER_JULIAN_CENTURY, JD_J2000, OBLIQUITY_J2000_RAD
from orbitdeck.physics.frames import rot1

ARCSEC = np.pi / (180.0 * 3600.0)
DEG = np.pi / 180.0


def _spherical_to_cartesian(lon, lat, dist):
    return np.stack([dist * np.cos(lat) * np.cos(lon), dist * np.cos(lat) * np.sin(lon), dist * np.sin(lat)], -1)


def sun_ecliptic_j2000_km(T):
    M = (357.5256 + 35999.049 * T) * DEG
    lon = 282.9400 * DEG + M + (6892.0 * np.sin(M) + 72.0 * np.sin(2 * M)) * ARCSEC
    dist = (149.619 - 2.499 * np.cos(M) - 0.021 * np.cos(2 * M)) * 1.0e6
    return _spherical_to_cartesian(lon, np.zeros_like(lon), dist)


def moon_ecliptic_j2000_km(T):
    L0 = (218.31617 + 481267.88088 * T - 1.3972 * T) * DEG
    l = (134.96292 + 477198.86753 * T) * DEG  # noqa: E741  (Moon's mean anomaly, as in the source)
    lp = (357.52543 + 35999.04944 * T) * DEG
    F = (93.27283 + 483202.01873 * T) * DEG
    D = (297.85027 + 445267.11135 * T) * DEG
    dlon = (
        22640 * np.sin(l) + 769 * np.sin(2 * l) - 4586 * np.sin(l - 2 * D) + 2370 * np.sin(2 * D)
        - 668 * np.sin(lp) - 412 * np.sin(2 * F) - 212 * np.sin(2 * l - 2 * D) - 206 * np.sin(l + lp - 2 * D)
        + 192 * np.sin(l + 2 * D) - 165 * np.sin(lp - 2 * D) + 148 * np.sin(l - lp) - 125 * np.sin(D)
        - 110 * np.sin(l + lp) - 55 * np.sin(2 * F - 2 * D)
    ) * ARCSEC
    lon = L0 + dlon
    lat = (
        18520 * np.sin(F + dlon + (412 * np.sin(2 * F) + 541 * np.sin(lp)) * ARCSEC)
        - 526 * np.sin(F - 2 * D) + 44 * np.sin(l + F - 2 * D) - 31 * np.sin(-l + F - 2 * D)
        - 25 * np.sin(-2 * l + F) - 23 * np.sin(lp + F - 2 * D) + 21 * np.sin(-l + F) + 11 * np.sin(-lp + F - 2 * D)
    ) * ARCSEC
    dist = (
        385000 - 20905 * np.cos(l) - 3699 * np.cos(2 * D - l) - 2956 * np.cos(2 * D) - 570 * np.cos(2 * l)
        + 246 * np.cos(2 * l - 2 * D) - 205 * np.cos(lp - 2 * D) - 171 * np.cos(l + 2 * D) - 152 * np.cos(l + lp - 2 * D)
    )
    return _spherical_to_cartesian(lon, lat, dist)


class LowPrecisionSeries:
    name = "analytic"

    def moon_sun_icrf_km(self, jd_tdb):
        T = (np.atleast_1d(np.asarray(jd_tdb, dtype=float)) - JD_J2000) / DAYS_PER_JULIAN_CENTURY
        ecl_to_icrf = rot1(-OBLIQUITY_J2000_RAD)
        return moon_ecliptic_j2000_km(T) @ ecl_to_icrf.T, sun_ecliptic_j2000_km(T) @ ecl_to_icrf.T
