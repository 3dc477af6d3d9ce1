"""The compiled kernels of ``shadow.py`` (the models and radii are described there)."""

from __future__ import annotations

from math import acos, asin, pi, sqrt

import numba as nb

from orbitdeck.physics.shadow import EARTH_RADIUS_KM, MOON_RADIUS_SHADOW_KM, SUN_RADIUS_KM


@nb.njit(cache=True, nogil=True)
def disc_overlap_fraction(a, b, c):
    """Fraction of a disc of radius a hidden by a disc of radius b, centres c apart (angles, rad)."""
    if c >= a + b:
        return 0.0
    if c <= b - a:          # the Sun's disc entirely behind the body
        return 1.0
    if c <= a - b:          # the body entirely inside the Sun's disc (annular)
        return (b * b) / (a * a)
    x = (c * c + a * a - b * b) / (2.0 * c)
    y = sqrt(max(a * a - x * x, 0.0))
    area = a * a * acos(min(1.0, max(-1.0, x / a))) + b * b * acos(min(1.0, max(-1.0, (c - x) / b))) - c * y
    return area / (pi * a * a)


@nb.njit(cache=True, nogil=True)
def body_shadow(rx, ry, rz, bx, by, bz, sx, sy, sz, body_radius, conical):
    """Shadow fraction from one occulter: spacecraft r, occulter centre b, Sun centre s (same frame, km)."""
    dsx, dsy, dsz = sx - rx, sy - ry, sz - rz          # spacecraft → Sun
    dbx, dby, dbz = bx - rx, by - ry, bz - rz          # spacecraft → body
    ds = sqrt(dsx * dsx + dsy * dsy + dsz * dsz)
    db = sqrt(dbx * dbx + dby * dby + dbz * dbz)
    if db <= body_radius:
        return 1.0                                        # inside the body (impact): dark
    dot = (dsx * dbx + dsy * dby + dsz * dbz) / (ds * db)
    if conical:
        if dot <= 0.0:
            return 0.0                                    # the body is not between (angle > 90°)
        a = asin(min(1.0, SUN_RADIUS_KM / ds))
        b = asin(min(1.0, body_radius / db))
        c = acos(min(1.0, max(-1.0, dot)))
        return disc_overlap_fraction(a, b, c)
    # cylindrical: behind the body along the Sun line and within its radius of that line
    ux, uy, uz = dsx / ds, dsy / ds, dsz / ds
    along = -(dbx * ux + dby * uy + dbz * uz)               # (r − b)·ŝ: < 0 behind the body
    if along >= 0.0:
        return 0.0
    px, py, pz = -dbx - along * ux, -dby - along * uy, -dbz - along * uz
    return 1.0 if px * px + py * py + pz * pz < body_radius * body_radius else 0.0


@nb.njit(cache=True, nogil=True)
def shadow_fraction(rx, ry, rz, ex, ey, ez, sx, sy, sz, conical):
    """Moon-centred frame: spacecraft r, Earth e, Sun s [km] → shadow fraction 0 (sunlit) … 1 (umbra)."""
    moon = body_shadow(rx, ry, rz, 0.0, 0.0, 0.0, sx, sy, sz, MOON_RADIUS_SHADOW_KM, conical)
    earth = body_shadow(rx, ry, rz, ex, ey, ez, sx, sy, sz, EARTH_RADIUS_KM, conical)
    return moon if moon > earth else earth


@nb.njit(cache=True, nogil=True)
def fractions_moon_earth(r, e, s, conical, out_m, out_e):
    """Rows of spacecraft r, Earth e, Sun s (Moon-centred, km) → the Moon's and the Earth's shadow fractions."""
    for k in range(r.shape[0]):
        out_m[k] = body_shadow(r[k, 0], r[k, 1], r[k, 2], 0.0, 0.0, 0.0, s[k, 0], s[k, 1], s[k, 2],
                               MOON_RADIUS_SHADOW_KM, conical)
        out_e[k] = body_shadow(r[k, 0], r[k, 1], r[k, 2], e[k, 0], e[k, 1], e[k, 2], s[k, 0], s[k, 1], s[k, 2],
                               EARTH_RADIUS_KM, conical)
