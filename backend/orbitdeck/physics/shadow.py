"""Shadows on the spacecraft: the Moon's and the Earth's, conical with penumbra or cylindrical.

Conical model (Montenbruck & Gill, Satellite Orbits, §3.4.2): seen from the spacecraft, the Sun
(apparent radius a = asin(R_sun/|s − r|)) and the occulting body (b = asin(R_b/|r_b − r|)) are two
discs whose centres are c apart; the visible fraction of the solar disc is 1 − (overlap area)/(π a²),
the overlap of two circles of radii a, b at distance c (exact for discs; the small-angle flat-sky
approximation of the spherical caps, ≤ 1e-4 relative here). Shadow fraction ν_shadow = 1 − visible:
0 sunlit, 1 umbra, between in the penumbra (and in an annular eclipse, where b < a).

Cylindrical model: umbra (1) where the spacecraft is behind the body (r·ŝ < 0 relative to it) within
its radius of the Sun line, else 0 (no penumbra).

Radii: Sun 695,700 km (IAU 2015 nominal), Earth 6,378.137 km (equatorial, WGS-84), Moon 1,737.4 km
(thesis §3.3). Two occulters: the larger shadow fraction of the two is taken (they never overlap for
a lunar orbiter except in a lunar eclipse, when the Moon itself is in the Earth's shadow).
"""

from __future__ import annotations

import numpy as np

from orbitdeck.physics.constants import MOON_RADIUS_KM

SUN_RADIUS_KM = 695700.0
EARTH_RADIUS_KM = 6378.137
MOON_RADIUS_SHADOW_KM = MOON_RADIUS_KM
KERNELS = ("disc_overlap_fraction", "body_shadow", "shadow_fraction", "fractions_moon_earth")


def _fractions_moon_earth(r, e, s, conical, out_m, out_e):
    """The compiled kernel: ahead-of-time built (``orbitdeck/aot.py``) or numba's (``shadow_kernels.py``)."""
    from orbitdeck import aot

    built = aot.kernels()
    if built is not None:
        return built.shadow_fractions_moon_earth(r, e, s, bool(conical), out_m, out_e)
    from orbitdeck.physics.shadow_kernels import fractions_moon_earth

    return fractions_moon_earth(r, e, s, conical, out_m, out_e)


def __getattr__(name):
    """The numba kernels by their former names here (``shadow.body_shadow`` …), imported when first asked for."""
    if name in KERNELS:
        from orbitdeck.physics import shadow_kernels

        return getattr(shadow_kernels, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def shadow_fractions(r: np.ndarray, earth: np.ndarray, sun: np.ndarray, conical: bool = True) -> np.ndarray:
    """Rows of r, Earth and Sun positions (Moon-centred, any common frame, km) → shadow fractions."""
    r, earth, sun = (np.ascontiguousarray(np.atleast_2d(x), dtype=np.float64) for x in (r, earth, sun))
    moon_part, earth_part = np.empty(len(r)), np.empty(len(r))
    _fractions_moon_earth(r, earth, sun, conical, moon_part, earth_part)
    return np.maximum(moon_part, earth_part)


def beta_angle_deg(r: np.ndarray, v_inertial: np.ndarray, sun: np.ndarray) -> np.ndarray:
    """β = asin(ĥ·ŝ): the Sun's elevation above the orbit plane [deg] (rows, any common frame)."""
    h = np.cross(r, v_inertial)
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    s = sun - r
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    return np.degrees(np.arcsin(np.clip(np.einsum("ij,ij->i", h, s), -1.0, 1.0)))


def eclipse_events(t: np.ndarray, fraction: np.ndarray, level: float = 0.5) -> list[dict]:
    """Entries and exits where the shadow fraction crosses ``level`` (linear between samples) [s]."""
    out = []
    above = fraction >= level
    for k in np.nonzero(above[1:] != above[:-1])[0]:
        f0, f1 = fraction[k], fraction[k + 1]
        tc = t[k] + (level - f0) / (f1 - f0) * (t[k + 1] - t[k]) if f1 != f0 else t[k + 1]
        out.append({"t_s": float(tc), "event": "entry" if f1 > f0 else "exit"})
    return out


def _hermite(t0, t1, r0, r1, v0, v1, tau):
    """Cubic Hermite position at times tau in [t0, t1] from end positions and velocities (rows)."""
    h = np.atleast_1d(t1 - t0)[:, None]
    s = ((tau - t0) / (t1 - t0)).reshape(-1, 1)
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * r0 + h10 * h * v0 + h01 * r1 + h11 * h * v1


CHUNK = 65536        # sub-samples evaluated at once (≈ 10 MB of work arrays)
SUBSAMPLES = 16      # Hermite sub-samples per output interval: a penumbra (≈10-20 s at 100 km) is bracketed finely


def lighting(t, r_rot, v_rot, earth_at, sun_at, conical: bool = True) -> dict:
    """Shadow fraction at the samples, eclipse intervals (fraction ≥ 1/2) and the time-averaged shadow fraction.

    Between output samples the position is the cubic Hermite interpolant of the sampled state (error
    ∝ (n h)⁴: crossing times good to ≈1 s at a 600 s output step at 100 km altitude, 0.05 s at 60 s), sampled
    SUBSAMPLES times per interval; crossings of half shadow are refined by bisection on that interpolant.
    ``earth_at(t)``, ``sun_at(t)`` give Moon-centred positions in the same (rotating) frame.
    """
    t = np.asarray(t, dtype=float)
    r, v = np.asarray(r_rot, dtype=float), np.asarray(v_rot, dtype=float)
    n = len(t)
    if n < 2:
        f = shadow_fractions(r, earth_at(t), sun_at(t), conical) if n else np.empty(0)
        return {"fraction_at_samples": f, "eclipses": [], "shadow_time_fraction": float(f.mean()) if n else 0.0}
    m = SUBSAMPLES
    frac_s = np.linspace(0.0, 1.0, m + 1)[:-1]
    tt = (t[:-1, None] + (t[1:] - t[:-1])[:, None] * frac_s[None, :]).ravel()
    tt = np.append(tt, t[-1])
    fm_, fe_ = np.empty(len(tt)), np.empty(len(tt))
    for a in range(0, len(tt), CHUNK):          # bounded memory: the sub-samples of CHUNK/SUBSAMPLES intervals at a time
        tc = tt[a:a + CHUNK]
        k = np.minimum(np.searchsorted(t, tc, side="right") - 1, n - 2)
        rr = np.ascontiguousarray(_hermite(t[k], t[k + 1], r[k], r[k + 1], v[k], v[k + 1], tc))
        _fractions_moon_earth(rr, np.ascontiguousarray(earth_at(tc)), np.ascontiguousarray(sun_at(tc)), conical,
                              fm_[a:a + CHUNK], fe_[a:a + CHUNK])
    f = np.maximum(fm_, fe_)

    def fractions_at(x):
        kk = np.clip(np.searchsorted(t, x, side="right") - 1, 0, n - 2)
        p = np.ascontiguousarray(_hermite(t[kk], t[kk + 1], r[kk], r[kk + 1], v[kk], v[kk + 1], x))
        return shadow_fractions(p, earth_at(x), sun_at(x), conical)

    eclipses, entry, body = [], None, None
    dark = f >= 0.5
    if dark[0]:
        entry, body = float(tt[0]), "moon" if fm_[0] >= fe_[0] else "earth"
    crossings = np.nonzero(dark[1:] != dark[:-1])[0]
    a, b = tt[crossings].copy(), tt[crossings + 1].copy()
    active = np.arange(len(crossings))
    for _ in range(40):                          # bisection of every crossing at once, each to < 1e-3 s
        if not len(active):
            break
        mid = 0.5 * (a[active] + b[active])
        same = (fractions_at(mid) >= 0.5) == dark[crossings[active]]
        a[active[same]] = mid[same]
        b[active[~same]] = mid[~same]
        active = active[b[active] - a[active] >= 1e-3]
    for j, tc in zip(crossings, 0.5 * (a + b)):
        tc = float(tc)
        if not dark[j]:
            entry, body = tc, "moon" if fm_[j + 1] >= fe_[j + 1] else "earth"
        else:
            eclipses.append({"entry_s": float(entry), "exit_s": tc, "duration_s": float(tc - entry), "body": body})
            entry = None
    if entry is not None:
        eclipses.append({"entry_s": float(entry), "exit_s": None, "duration_s": float(tt[-1] - entry), "body": body})
    w = np.diff(tt)
    shadow_time = float(np.sum(0.5 * (f[1:] + f[:-1]) * w)) / float(tt[-1] - tt[0])
    return {"fraction_at_samples": f[::m], "eclipses": eclipses, "shadow_time_fraction": shadow_time}


def ltan_hours(r: np.ndarray, v_inertial: np.ndarray, sun: np.ndarray) -> np.ndarray:
    """Local solar time of the ascending node [h]: 12 h + the node's angle east of the Sun, in the equator."""
    h = np.cross(r, v_inertial)
    node = np.stack([-h[:, 1], h[:, 0], np.zeros(len(h))], 1)
    phi = np.arctan2(sun[:, 0] * node[:, 1] - sun[:, 1] * node[:, 0], sun[:, 0] * node[:, 0] + sun[:, 1] * node[:, 1])
    return np.mod(12.0 + np.degrees(phi) / 15.0, 24.0)
