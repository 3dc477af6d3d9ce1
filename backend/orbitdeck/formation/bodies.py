"""Central bodies and the target's circular orbit: mean motion n = sqrt(mu / R^3) (paper eq 3).

GM values: Earth 398600.4418 km^3/s^2 (WGS-84/EGM96, the value GEO studies use); Moon
4902.800066 km^3/s^2 (DE421). The default target radius for Earth is the geostationary
radius 42164 km used by the paper's figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from orbitdeck.physics.constants import MOON_RADIUS_KM, MU_MOON_DE421_KM3_S2

EARTH_MU_KM3_S2 = 398600.4418
EARTH_EQUATORIAL_RADIUS_KM = 6378.137
GEO_RADIUS_KM = 42164.0


@dataclass(frozen=True)
class CentralBody:
    name: str
    mu_km3_s2: float
    radius_km: float
    default_orbit_radius_km: float
    max_orbit_radius_km: float  # roughly the Hill sphere: beyond it two-body motion is meaningless


BODIES = {
    "earth": CentralBody("earth", EARTH_MU_KM3_S2, EARTH_EQUATORIAL_RADIUS_KM, GEO_RADIUS_KM, 1.5e6),
    "moon": CentralBody("moon", MU_MOON_DE421_KM3_S2, MOON_RADIUS_KM, MOON_RADIUS_KM + 100.0, 6.0e4),
}


@dataclass(frozen=True)
class TargetOrbit:
    """The target's circular orbit in SI units: mu [m^3/s^2], radius [m]."""

    body: str
    mu_m3_s2: float
    radius_m: float

    @property
    def n(self) -> float:
        """Mean motion = angular rate of the CW frame [rad/s] (eq 3)."""
        return mean_motion(self.mu_m3_s2, self.radius_m)

    @property
    def period_s(self) -> float:
        return 2.0 * math.pi / self.n


def mean_motion(mu_m3_s2: float, radius_m: float) -> float:
    """n = sqrt(mu / R^3) [rad/s], paper eq 3."""
    return math.sqrt(mu_m3_s2 / radius_m**3)


def target_orbit(body: str, orbit_radius_km: float, mu_km3_s2: float | None = None) -> TargetOrbit:
    mu = BODIES[body].mu_km3_s2 if mu_km3_s2 is None else mu_km3_s2
    return TargetOrbit(body, mu * 1e9, orbit_radius_km * 1e3)
