"""Time scales: ISO 8601 UTC → Julian date in UTC, TT and TDB.

UTC → TAI by the IERS leap-second table (TAI−UTC, 1972 onwards; before 1972 the 1972 value
10 s is used, an approximation of the then rubber-second UTC), TT = TAI + 32.184 s, and
TDB − TT ≈ 0.001657 sin g + 0.000014 sin 2g s (Fairhead & Bretagnon; accuracy ~30 µs).
"""

from __future__ import annotations

from datetime import datetime, timezone
from math import radians, sin

from orbitdeck.physics.constants import SECONDS_PER_DAY, TT_MINUS_TAI_S

# (year, month, day) from which TAI−UTC has the given value [s]
LEAP_SECONDS = [
    ((1972, 1, 1), 10), ((1972, 7, 1), 11), ((1973, 1, 1), 12), ((1974, 1, 1), 13), ((1975, 1, 1), 14),
    ((1976, 1, 1), 15), ((1977, 1, 1), 16), ((1978, 1, 1), 17), ((1979, 1, 1), 18), ((1980, 1, 1), 19),
    ((1981, 7, 1), 20), ((1982, 7, 1), 21), ((1983, 7, 1), 22), ((1985, 7, 1), 23), ((1988, 1, 1), 24),
    ((1990, 1, 1), 25), ((1991, 1, 1), 26), ((1992, 7, 1), 27), ((1993, 7, 1), 28), ((1994, 7, 1), 29),
    ((1996, 1, 1), 30), ((1997, 7, 1), 31), ((1999, 1, 1), 32), ((2006, 1, 1), 33), ((2009, 1, 1), 34),
    ((2012, 7, 1), 35), ((2015, 7, 1), 36), ((2017, 1, 1), 37),
]


def parse_utc(iso: str) -> datetime:
    dt = datetime.fromisoformat(iso.replace("Z", "+00:00"))
    if dt.tzinfo is None:
        dt = dt.replace(tzinfo=timezone.utc)
    return dt.astimezone(timezone.utc)


def julian_date(dt: datetime) -> float:
    """Julian date of a UTC calendar date-time (Fliegel-Van Flandern day number)."""
    y, m, d = dt.year, dt.month, dt.day
    a = (14 - m) // 12
    yy = y + 4800 - a
    mm = m + 12 * a - 3
    jdn = d + (153 * mm + 2) // 5 + 365 * yy + yy // 4 - yy // 100 + yy // 400 - 32045
    frac = (dt.hour - 12) / 24.0 + dt.minute / 1440.0 + (dt.second + dt.microsecond * 1e-6) / SECONDS_PER_DAY
    return jdn + frac


def tai_minus_utc(dt: datetime) -> int:
    value = 10
    for (y, m, d), v in LEAP_SECONDS:
        if (dt.year, dt.month, dt.day) >= (y, m, d):
            value = v
    return value


def tdb_minus_tt_s(jd_tt: float) -> float:
    g = radians(357.53 + 0.9856003 * (jd_tt - 2451545.0))
    return 0.001657 * sin(g) + 0.000014 * sin(2.0 * g)


def utc_iso_to_jd_tdb(iso: str) -> float:
    """Julian date (TDB) of an ISO 8601 UTC epoch such as ``2007-03-01T00:00:00Z``."""
    dt = parse_utc(iso)
    jd_utc = julian_date(dt)
    jd_tt = jd_utc + (tai_minus_utc(dt) + TT_MINUS_TAI_S) / SECONDS_PER_DAY
    return jd_tt + tdb_minus_tt_s(jd_tt) / SECONDS_PER_DAY
