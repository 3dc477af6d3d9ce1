"""Geocentric Moon and Sun positions (ICRF, km): JPL DE421 or a low-precision analytic series.

``get_ephemeris(name)`` returns an object with ``moon_sun_icrf_km(jd_tdb) -> (r_moon, r_sun)``
(arrays (N, 3), geocentric). DE421 also provides the lunar physical librations.
"""

from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=None)
def get_ephemeris(name: str):
    if name == "de421":
        from orbitdeck.physics.ephemeris.de421 import DE421

        return DE421()
    if name == "analytic":
        from orbitdeck.physics.ephemeris.analytic import LowPrecisionSeries

        return LowPrecisionSeries()
    raise ValueError(f"unknown ephemeris {name!r}; allowed ['de421', 'analytic']")
