"""The physical floor of Sun-synchronous maintenance and the verdict for a thruster and a tank.

Floors (what ANY control must spend to turn the node at Ω̇_ss when nature turns it at Ω̇_nat):

- Δv floor: out-of-plane impulses where they move the node most, at the orbit's extreme
  latitudes (argument of latitude 90°/270°), dΩ = Δv_N r sin u/(h sin i) = Δv_N/(v sin i) for a
  near-circular orbit, so Δv_floor = v sin i |Ω̇_ss − Ω̇_nat| T.
- Thrust floor: the least constant thrust that holds the rate: normal thrust switching sign with
  sin u gives ⟨|sin u|⟩ = 2/π of the impulsive efficiency, so F_floor = (π/2) m v sin i |Ω̇_ss − Ω̇_nat|.

v = √(μ/a); Ω̇_nat from ``physics.node_rate`` (J2 and the Earth's and Sun's averaged tides). With a power
model the thruster's maximum is taken at its time-averaged availability (∫φ dt / T, the light): a lower bound
on what the floor needs, since shadow may fall where out-of-plane thrust works best. The duty cycle the light
allows (the fraction of the time the thruster can run at all, φ > 0) raises the floor on the thrust while it
runs: F_floor / duty (``thrust_floor_when_runnable_N``); a thruster below it cannot hold the rate either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from orbitdeck.physics.node_rate import natural_node_rate

SECONDS_PER_YEAR = 365.25 * 86400.0


@dataclass(frozen=True)
class Floors:
    node_rate_natural_rad_s: float
    node_rate_terms_rad_s: dict
    node_rate_needed_rad_s: float       # |Ω̇_ss − Ω̇_nat|
    speed_kms: float
    dv_floor_per_day_ms: float
    thrust_floor_per_kg_N: float        # F_floor / m

    def dv_floor_ms(self, duration_s: float) -> float:
        return self.dv_floor_per_day_ms * duration_s / 86400.0

    def thrust_floor_N(self, mass_kg: float) -> float:
        return self.thrust_floor_per_kg_N * mass_kg


def sun_synchronous_floors(a_km: float, e: float, i_rad: float, mu: float, radius_km: float, j2: float,
                           ss_rate_rad_s: float, earth: bool = True, sun: bool = True) -> Floors:
    terms = natural_node_rate(a_km, e, i_rad, mu, radius_km, j2, earth, sun)
    need = abs(ss_rate_rad_s - terms["total"])
    v = math.sqrt(mu / a_km)
    s = abs(math.sin(i_rad))
    return Floors(terms["total"], terms, need, v, v * 1000.0 * s * need * 86400.0, 0.5 * math.pi * v * 1000.0 * s * need)


def verdict(*, thruster: str, thrust_available_N: float, thrust_min_N: float | None, limit_thrust: bool,
            wet_mass_kg: float, propellant_kg: float, has_tank: bool, floors: Floors, duration_s: float,
            peak_thrust_N: float, peak_t_s: float, first_over_thruster_s: float | None, propellant_used_kg: float,
            exhausted_at_s: float | None, dv_ms: float, duty_cycle: float, duty_cycle_max: float,
            below_min_fraction: float | None, node_error_max_deg: float, node_error_limit_deg: float,
            node_error_first_over_s: float | None, inclination_error_max_deg: float,
            inclination_error_limit_deg: float, inclination_error_first_over_s: float | None,
            converged: bool, softened_arcs: int, availability: float = 1.0, runnable_fraction: float = 1.0,
            battery_empty_at_s: float | None = None) -> dict:
    """``result.feasibility``: floors, ratios, the verdict with every broken limit and when it first broke."""
    floor_N = floors.thrust_floor_N(wet_mass_kg)
    dv_floor = floors.dv_floor_ms(duration_s)
    reasons, warnings = [], []
    finite_thruster = math.isfinite(thrust_available_N)
    mean_available = thrust_available_N * availability if finite_thruster else thrust_available_N
    floor_runnable_N = floor_N / runnable_fraction if runnable_fraction > 0 else math.inf
    if finite_thruster and mean_available < floor_N:
        light = (f" ({100 * availability:.1f} % of {thrust_available_N:.4g} N on average: the arrays' light)"
                 if availability < 1.0 else "")
        reasons.append({"limit": "physics", "t_s": 0.0,
                        "text": f"the thruster's {mean_available:.4g} N{light} is below the physical floor "
                                f"{floor_N:.4g} N at {wet_mass_kg:.6g} kg: no control can hold the Sun-synchronous "
                                f"node rate (feasible below {mean_available / floors.thrust_floor_per_kg_N:.5g} kg)"
                                + (f"; running {100 * runnable_fraction:.1f} % of the time it needs "
                                   f"{floor_runnable_N:.4g} N while it runs" if runnable_fraction < 1.0 else "")})
    if battery_empty_at_s is not None:
        reasons.append({"limit": "battery", "t_s": battery_empty_at_s,
                        "text": f"the battery is empty at t = {battery_empty_at_s / 86400.0:.3f} d: the bus loses power"})
    if finite_thruster and first_over_thruster_s is not None:
        reasons.append({"limit": "thrust", "t_s": first_over_thruster_s,
                        "text": f"the controller asks {peak_thrust_N:.4g} N (peak at t = {peak_t_s:.1f} s); the "
                                f"thruster gives {thrust_available_N:.4g} N"})
    if has_tank and exhausted_at_s is not None:
        reasons.append({"limit": "propellant", "t_s": exhausted_at_s,
                        "text": f"the {propellant_kg:.4g} kg tank is empty at t = {exhausted_at_s / 86400.0:.3f} d"})
    if duty_cycle > duty_cycle_max + 1e-12:
        reasons.append({"limit": "duty cycle", "t_s": None,
                        "text": f"the thruster fires {100 * duty_cycle:.1f} % of the time; allowed "
                                f"{100 * duty_cycle_max:.1f} %"})
    if node_error_first_over_s is not None:
        reasons.append({"limit": "node error", "t_s": node_error_first_over_s,
                        "text": f"node error reaches {node_error_max_deg:.3g} deg; required ≤ {node_error_limit_deg:g} deg"})
    if inclination_error_first_over_s is not None:
        reasons.append({"limit": "inclination error", "t_s": inclination_error_first_over_s,
                        "text": f"inclination error reaches {inclination_error_max_deg:.3g} deg; required ≤ "
                                f"{inclination_error_limit_deg:g} deg"})
    if not converged:
        reasons.append({"limit": "controller", "t_s": None, "text": "an arc did not converge (see arcs)"})
    if softened_arcs:
        warnings.append(f"{softened_arcs} Controller B arc(s) could not reach their terminal target under the "
                        "thrust cap and were softened (see arcs: terminal_reached_fraction)")
    if below_min_fraction:
        warnings.append(f"{100 * below_min_fraction:.1f} % of the time the law asks for a non-zero thrust below "
                        f"the thruster's minimum {thrust_min_N:g} N (throttle floor: pulse or switch off)")
    rate = propellant_used_kg / duration_s * SECONDS_PER_YEAR if duration_s > 0 else 0.0
    times = [r["t_s"] for r in reasons if r["t_s"] is not None]
    return {
        "thruster": thruster,
        "thrust_available_N": thrust_available_N if finite_thruster else None,
        "thrust_min_N": thrust_min_N,
        "thrust_availability": availability,
        "thrust_available_mean_N": mean_available if finite_thruster else None,
        "runnable_fraction": runnable_fraction,
        "thrust_floor_when_runnable_N": floor_runnable_N,
        "limit_thrust": limit_thrust,
        "node_rate_natural_deg_per_day": math.degrees(floors.node_rate_natural_rad_s) * 86400.0,
        "node_rate_terms_deg_per_day": {k: math.degrees(v) * 86400.0 for k, v in floors.node_rate_terms_rad_s.items()},
        "node_rate_needed_deg_per_day": math.degrees(floors.node_rate_needed_rad_s) * 86400.0,
        "dv_floor_ms": dv_floor,
        "dv_floor_per_year_ms": floors.dv_floor_per_day_ms * 365.25,
        "thrust_floor_N": floor_N,
        "thrust_floor_per_kg_N": floors.thrust_floor_per_kg_N,
        "dv_ms": dv_ms,
        "dv_to_floor": dv_ms / dv_floor if dv_floor > 0 else None,
        "thrust_peak_N": peak_thrust_N,
        "thrust_peak_t_s": peak_t_s,
        "thrust_peak_to_floor": peak_thrust_N / floor_N if floor_N > 0 else None,
        "thrust_peak_to_available": peak_thrust_N / thrust_available_N if finite_thruster else None,
        "propellant_used_kg": propellant_used_kg,
        "propellant_tank_kg": propellant_kg if has_tank else None,
        "propellant_per_year_kg": rate,
        "years_of_propellant": (propellant_kg / rate if rate > 0 else None) if has_tank else None,
        "mass_feasible_max_kg": (mean_available / floors.thrust_floor_per_kg_N
                                 if finite_thruster and floors.thrust_floor_per_kg_N > 0 else None),
        "duty_cycle": duty_cycle,
        "below_min_thrust_fraction": below_min_fraction,
        "node_error_max_deg": node_error_max_deg,
        "inclination_error_max_deg": inclination_error_max_deg,
        "verdict": "infeasible" if reasons else "feasible",
        "reasons": reasons,
        "first_violation_t_s": min(times) if times else None,
        "warnings": warnings,
        "floors_include": "J2 (from the field's C20), the Earth's and the Sun's orbit-averaged tides; v = sqrt(mu/a)",
    }
