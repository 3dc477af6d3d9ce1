"""JPL DE421 via jplephem (the ``de421`` package, jplephem's older layout), 1900-2050."""

from __future__ import annotations

import numpy as np


class DE421:
    name = "de421"

    def __init__(self):
        import de421
        from jplephem.ephem import Ephemeris

        self._eph = Ephemeris(de421)
        self.emrat = float(self._eph.EMRAT)

    def moon_sun_icrf_km(self, jd_tdb):
        """Geocentric Moon and Sun, (N, 3) km, ICRF. Earth = EMB − Moon/(1 + EMRAT)."""
        jd = np.atleast_1d(np.asarray(jd_tdb, dtype=float))
        moon = self._eph.position("moon", jd).T
        emb = self._eph.position("earthmoon", jd).T
        sun = self._eph.position("sun", jd).T
        earth = emb - moon / (1.0 + self.emrat)
        return moon, sun - earth

    def librations(self, jd_tdb):
        """(φ, θ, ψ) [rad] and their rates [rad/day], each (N,)."""
        jd = np.atleast_1d(np.asarray(jd_tdb, dtype=float))
        pv = self._eph.compute("librations", jd)
        return pv[0], pv[1], pv[2], pv[3], pv[4], pv[5]
