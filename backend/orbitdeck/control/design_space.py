"""The analytic design space of Sun-synchronous maintenance: floors over inclination and altitude,
and the inclination where nature alone turns the node at the Sun-synchronous rate.

The floors are those of :mod:`orbitdeck.control.feasibility` (Δv floor v sin i |Ω̇_ss − Ω̇_nat| T,
thrust floor (π/2) m v sin i |Ω̇_ss − Ω̇_nat|) with the natural rate Ω̇_nat of a chosen model:

- ``j2``: J2 only (Vallado eq 9-41);
- ``zonal``: the even zonals J2 … J_n of the field (``physics.zonal_node_rate``; J2 keeps its
  (R/p)² form, J4 … J_n first order at e = 0);
- ``zonal+earth``, ``zonal+earth+sun``: plus the Earth's and the Sun's doubly averaged tides
  (``physics.node_rate``).

``j2+earth+sun`` is exactly what every control result's ``feasibility`` uses, so a cell of these
maps equals the per-run floor at the same orbit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from orbitdeck.physics.node_rate import natural_node_rate
from orbitdeck.physics.zonal_node_rate import zonal_node_rate

MODELS = ("j2", "j2+earth+sun", "zonal", "zonal+earth", "zonal+earth+sun")


def model_name(zonal: bool, earth: bool, sun: bool) -> str:
    """The model string of a force model's terms, e.g. ``zonal+earth+sun``."""
    return "+".join(["zonal" if zonal else "j2"] + (["earth"] if earth else []) + (["sun"] if sun else []))


MODEL_TEXT = {
    "j2": "J2 only",
    "j2+earth+sun": "J2, the Earth's and the Sun's averaged tides (the per-run feasibility floor)",
    "zonal": "even zonals J2…Jn of the field (first order, near-circular)",
    "zonal+earth": "even zonals and the Earth's averaged tide",
    "zonal+earth+sun": "even zonals, the Earth's and the Sun's averaged tides",
}


@dataclass(frozen=True)
class Body:
    """The central body's field as the analytic rates need it."""

    mu: float
    radius_km: float
    zonals: dict            # {n: J_n}, unnormalized; J2 = zonals[2]

    @property
    def j2(self) -> float:
        return self.zonals.get(2, 0.0)


def node_rate(body: Body, a_km: float, e: float, i_rad: float, model: str) -> dict[str, float]:
    """Natural node rate [rad/s] and its terms under ``model`` (one of :data:`MODELS`)."""
    parts = model.split("+")
    if parts[0] not in ("j2", "zonal") or not set(parts[1:]) <= {"earth", "sun"}:
        raise ValueError(f"unknown node-rate model {model!r}; allowed j2 or zonal, optionally +earth, +sun")
    earth = "earth" in parts
    sun = "sun" in parts
    terms = natural_node_rate(a_km, e, i_rad, body.mu, body.radius_km, body.j2, earth, sun)
    higher = 0.0
    if model.startswith("zonal"):
        higher = float(zonal_node_rate(a_km, i_rad, body.mu, body.radius_km,
                                       {n: j for n, j in body.zonals.items() if n >= 4}))
    terms["zonal_higher"] = higher
    terms["total"] = terms["total"] + higher
    return terms


def floors_at(body: Body, a_km: float, e: float, i_rad: float, model: str, ss_rate_rad_s: float,
              mass_kg: float) -> dict[str, float]:
    """Thrust floor [N] at ``mass_kg``, Δv floor [m/s per day] and the rates [deg/day] at one orbit."""
    nat = node_rate(body, a_km, e, i_rad, model)["total"]
    need = abs(ss_rate_rad_s - nat)
    v_ms = math.sqrt(body.mu / a_km) * 1000.0
    s = abs(math.sin(i_rad))
    return {
        "thrust_floor_N": 0.5 * math.pi * mass_kg * v_ms * s * need,
        "dv_floor_per_day_ms": v_ms * s * need * 86400.0,
        "node_rate_natural_deg_per_day": math.degrees(nat) * 86400.0,
        "node_rate_needed_deg_per_day": math.degrees(need) * 86400.0,
    }


def natural_sun_synchronous_inclination(body: Body, a_km: float, e: float, model: str,
                                        ss_rate_rad_s: float) -> float | None:
    """The inclination [deg] where Ω̇_nat = Ω̇_ss (retrograde for a positive rate), or None if the
    model cannot turn the node that fast at this altitude: the first sign change on a 0.25° grid,
    refined by Brent's method on the scalar rate."""
    f = lambda i: node_rate(body, a_km, e, i, model)["total"] - ss_rate_rad_s
    lo, hi = (math.radians(90.0), math.radians(179.99)) if ss_rate_rad_s > 0 else (math.radians(0.01),
                                                                                    math.radians(90.0))
    grid = np.linspace(lo, hi, 361)
    vals = node_rate_over_inclination(body, a_km, e, grid, model) - ss_rate_rad_s
    change = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) <= 0)[0]
    if not len(change):
        return None
    k = int(change[0])
    if vals[k] == 0.0:
        return math.degrees(grid[k])
    return math.degrees(brentq(f, grid[k], grid[k + 1], xtol=1e-12))


def inclination_curves(body: Body, a_km: float, e: float, inclinations_deg, ss_rate_rad_s: float,
                       mass_kg: float, models=MODELS) -> dict:
    """Floors vs inclination, one curve per model, and each model's natural Sun-synchronous inclination."""
    curves = {}
    for model in models:
        rows = [floors_at(body, a_km, e, math.radians(i), model, ss_rate_rad_s, mass_kg) for i in inclinations_deg]
        curves[model] = {k: [r[k] for r in rows] for k in rows[0]} if rows else {}
        curves[model]["sun_synchronous_inclination_deg"] = natural_sun_synchronous_inclination(
            body, a_km, e, model, ss_rate_rad_s)
    return curves


def node_rate_over_inclination(body: Body, a_km: float, e: float, i_rad: np.ndarray, model: str) -> np.ndarray:
    """:func:`node_rate` ``["total"]`` for an array of inclinations: J2 and the tides are (their value at
    i = 0) × cos i, the higher zonals are evaluated on the array."""
    i_rad = np.asarray(i_rad, dtype=float)
    at_zero = node_rate(body, a_km, e, 0.0, model)
    total = (at_zero["j2"] + at_zero["earth"] + at_zero["sun"]) * np.cos(i_rad)
    if model.startswith("zonal"):
        total = total + zonal_node_rate(a_km, i_rad, body.mu, body.radius_km,
                                        {n: j for n, j in body.zonals.items() if n >= 4})
    return total


def altitude_inclination_map(body: Body, altitudes_km, inclinations_deg, e: float, model: str,
                             ss_rate_rad_s: float, mass_kg: float) -> dict:
    """Thrust floor [N] and Δv floor [m/s per year] on the grid (rows: altitude, columns: inclination),
    and the natural Sun-synchronous inclination of each altitude (None where none exists)."""
    i_rad = np.radians(np.asarray(inclinations_deg, dtype=float))
    thrust = np.empty((len(altitudes_km), len(i_rad)))
    dv = np.empty_like(thrust)
    for r, h in enumerate(altitudes_km):
        a = body.radius_km + float(h)
        need = np.abs(ss_rate_rad_s - node_rate_over_inclination(body, a, e, i_rad, model))
        v_ms = math.sqrt(body.mu / a) * 1000.0
        dv[r] = v_ms * np.abs(np.sin(i_rad)) * need * 86400.0 * 365.25
        thrust[r] = 0.5 * math.pi * mass_kg * v_ms * np.abs(np.sin(i_rad)) * need
    ss_line = [natural_sun_synchronous_inclination(body, body.radius_km + float(h), e, model, ss_rate_rad_s)
               for h in altitudes_km]
    return {"thrust_floor_N": thrust.tolist(), "dv_floor_per_year_ms": dv.tolist(),
            "sun_synchronous_inclination_deg": ss_line}
