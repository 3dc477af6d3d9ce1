"""``"kind": "control"``: a lunar orbiter under the thesis' optimal low-thrust controllers (§4-5).

The job layer's edge: the spec's degrees, days, N and m/s become the control layer's rad, s and
km/s² here, once; the result gets the propagate keys plus the control outputs, units in names.
"""

from __future__ import annotations

from functools import partial
from math import radians, sqrt

import numpy as np

from orbitdeck.control import cost as C
from orbitdeck.control.battery import merge as merge_battery
from orbitdeck.control.feasibility import sun_synchronous_floors, verdict
from orbitdeck.control.simulation import ControlSettings, Vehicle, simulate
from orbitdeck.control.scheduler import ScheduleSettings
from orbitdeck.jobs import partials
from orbitdeck.jobs.kinds.propagate import force_model_for, initial_rotating_state, output_times, trajectory_result
from orbitdeck.physics.constants import SECONDS_PER_DAY, STANDARD_GRAVITY_M_S2
from orbitdeck.physics.elements import cartesian_to_elements
from orbitdeck.physics.node_rate import j2_from_c20
from orbitdeck.propagation.propagate import Trajectory

U_SCALE = {"km/s^2": 1.0, "m/s^2": 1000.0}
CONTROL_UNITS = {
    "u_rotating_kms2": "km/s² (rotating-frame axes)", "u_rtn_kms2": "km/s² (radial, transverse, normal)",
    "thrust_N": "N", "thrust_mean_N": "N", "thrust_max_N": "N", "dv_ms": "m/s", "dv_cumulative_ms": "m/s",
    "propellant_kg": "kg", "costates": "λ_r [cost/km], λ_v [cost·s/km] of the cost L (see controller.u_unit)",
    "node_error_deg": "deg (inertial node − Sun-synchronous reference)", "inclination_error_deg": "deg",
    "mass_kg": "kg", "propellant_used_kg": "kg",
    "power": "t_s [s] (the arcs' dense samples), *_W [W], isp_s [s], soc [-] (state of charge), energy_balance [Wh]",
    "thrust_dense": "t_s [s], thrust_N [N], mass_kg [kg], arc [index]: samples inside every arc (≤ 10 s apart when "
                    "evaluated, 24 per arc and each arc's peak kept)",
}


def control_settings(spec, fm, x0) -> ControlSettings:
    c = spec.controller
    w = c.weights
    omega_m = fm.omega
    ss_rate = radians(c.sun_synchronous_rate_deg_per_day) / SECONDS_PER_DAY
    r, v = x0[:3], x0[3:] + np.cross([0.0, 0.0, omega_m], x0[:3])
    a0, e0, _i, raan0, _w, _nu = (float(q) for q in cartesian_to_elements(r, v, fm.mu))
    evec = ((v @ v - fm.mu / np.linalg.norm(r)) * r - (r @ v) * v) / fm.mu
    prop = spec.vehicle_propulsion()
    finite = np.isfinite(prop.thrust_max_N)
    vehicle = Vehicle(
        mass_kg=prop.wet_mass_kg, isp_s=prop.isp_s,
        thrust_cap_N=prop.thrust_max_N if (prop.limit_thrust and finite) else None,
        dry_mass_kg=prop.dry_mass_kg if spec.propulsion is not None else None,
        thrust_available_N=prop.thrust_max_N if finite else None, thrust_min_N=prop.thrust_min_N,
        power=None if prop.power is None else {**prop.power, "conical": spec.shadow_model == "conical"},
    )
    cp = C.make_params(
        w1=w.w1, w2=w.w2, w3=w.w3, u_scale=U_SCALE[c.u_unit], inertial_h=c.h_frame == "inertial",
        unit_vector_node=c.node_error == "unit-vector", omega0_rad=raan0, t0_s=0.0, ss_rate_rad_s=ss_rate,
        omega_m_rad_s=omega_m, i_target_rad=radians(c.target_inclination_deg),
        point_mass=c.partials == "point-mass", mu=fm.mu,
        bang_bang_eps=c.bang_bang_epsilon if c.thrust_profile == "bang-bang" else 0.0, w_a=w.w_a, w_e=w.w_e, a_ref_km=a0, e_ref=tuple(evec),
    )
    sched = ScheduleSettings(
        mode=c.mode, w1=w.w1, w2=w.w2, switch_latitude_rad=radians(c.switch_latitude_deg),
        node_window_rad=radians(c.node_window_deg), arc_s=c.arc_s, initial_correction_s=c.initial_correction_s,
        omega0_rad=raan0, ss_rate_rad_s=ss_rate, omega_m_rad_s=omega_m, mu=fm.mu,
    )
    t = c.terminal
    return ControlSettings(
        schedule=sched, cp=cp, solver=c.solver, lqr_replan_s=c.lqr_replan_s, max_iterations=c.max_iterations, residual_rel=c.residual_rel,
        residual_abs_kms2=c.residual_abs_kms2, terminal_target=t.target, position_tol_km=t.position_tol_km,
        velocity_tol_kms=t.velocity_tol_kms, plane_tol_rad=radians(t.plane_tol_deg), rtol=spec.integrator.rtol,
        atol_km=spec.integrator.atol_km, vehicle=vehicle, warm_start=c.warm_start,
    )


def _rtn(r: np.ndarray, v_in: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Components of u along radial, transverse (N × R) and orbit normal (inertial h)."""
    R = r / np.linalg.norm(r, axis=1, keepdims=True)
    N = np.cross(r, v_in)
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    T = np.cross(N, R)
    return np.stack([np.einsum("ij,ij->i", u, R), np.einsum("ij,ij->i", u, T), np.einsum("ij,ij->i", u, N)], 1)


def _fraction(thrust: np.ndarray, cap_N: float | None, above: bool) -> float | None:
    """Share of samples at the cap (≥ 99 %) or off (≤ 1 % of the cap); None without a cap."""
    if cap_N is None or not len(thrust):
        return None
    return float(np.mean(thrust >= 0.99 * cap_N) if above else np.mean(thrust <= 0.01 * cap_N))


def _wrap_deg(x):
    return (np.asarray(x) + 180.0) % 360.0 - 180.0


def _power_result(sim, prop, lighting: dict | None) -> dict | None:
    """result.power: the arrays' power, the thrusters' available and used power, Isp and state of charge at the
    arcs' dense samples, the eclipse fraction and the battery's energy balance (control/power.py, battery.py)."""
    pw = prop.power
    if pw is None:
        return None
    arcs = [a for a in sim.arcs if a.dense_power]
    cat = (lambda key, scale=1.0: [float(v) * scale for a in arcs for v in a.dense_power.get(key, [])])
    out = {
        "t_s": [float(v) for a in arcs for v in a.dense_t],
        "array_power_W": cat("array_kW", 1000.0), "thruster_power_available_W": cat("thruster_available_kW", 1000.0),
        "thruster_power_used_W": cat("thruster_used_kW", 1000.0),
        "isp_s": cat("isp_fraction", prop.isp_s), "from_battery": [bool(v) for a in arcs for v in a.dense_power["from_battery"]],
        "pointing": pw["pointing"], "normal_rtn": pw["normal_rtn"], "bus_load_W": pw["bus_load_kW"] * 1000.0,
        "operating_points": [{"power_kW": p, "thrust_N": f * prop.thrust_max_N / (prop.count * prop.throttle),
                              "isp_s": i * prop.isp_s} for p, f, i in pw["operating_points"]],
        "isp_follows_power": pw["isp_follows_power"],
        "eclipse_fraction": (lighting or {}).get("shadow_time_fraction"),
        "battery": pw["battery"],
    }
    tracks = [a.battery for a in sim.arcs if a.battery is not None]
    if tracks:
        out["soc"] = cat("soc")
        bal = merge_battery(tracks)
        cap = pw["battery"]["capacity_Wh"]
        soc_all = np.concatenate([tr.energy_Wh for tr in tracks]) / cap
        bal.update(soc_min_reached=float(soc_all.min()), soc_max_reached=float(soc_all.max()),
                   battery_refits=int(sum(a.battery_refits for a in sim.arcs)))
        out["energy_balance"] = bal
    return out


def _feasibility(spec, fm, x0, sim, prop, peak_arc, used, dv_ms, on_time, power=None) -> dict:
    """result.feasibility: the floors at the initial orbit, ratios and the verdict (control/feasibility.py)."""
    c = spec.controller
    r, v = x0[:3], x0[3:] + np.cross([0.0, 0.0, fm.omega], x0[:3])
    a, e, i, *_ = (float(q) for q in cartesian_to_elements(r, v, fm.mu))
    c20 = float(fm.kernel.field.C[2, 0]) if fm.kernel.field.C.shape[0] > 2 else 0.0
    floors = sun_synchronous_floors(a, e, i, fm.mu, fm.radius_km, j2_from_c20(c20),
                                    radians(c.sun_synchronous_rate_deg_per_day) / SECONDS_PER_DAY,
                                    spec.perturbations.earth, spec.perturbations.sun)
    req = spec.requirements
    arcs = sim.arcs
    T = sim.t_final

    def first_over(key, tkey, limit):
        for arc in arcs:
            if getattr(arc, key) > limit:
                return getattr(arc, tkey)
        return None

    over = [a.first_over_available_s for a in arcs if a.first_over_available_s is not None]
    below = sum(a.below_min_time_s for a in arcs)
    return verdict(
        thruster=prop.thruster, thrust_available_N=prop.thrust_max_N, thrust_min_N=prop.thrust_min_N,
        limit_thrust=prop.limit_thrust, wet_mass_kg=prop.wet_mass_kg, propellant_kg=prop.propellant_kg,
        has_tank=spec.propulsion is not None, floors=floors, duration_s=T,
        peak_thrust_N=peak_arc.thrust_peak_N if peak_arc else 0.0, peak_t_s=peak_arc.thrust_peak_t_s if peak_arc else 0.0,
        first_over_thruster_s=min(over) if over else None, propellant_used_kg=used, exhausted_at_s=sim.exhausted_at_s,
        dv_ms=dv_ms, duty_cycle=on_time / T if T > 0 else 0.0, duty_cycle_max=req.duty_cycle_max,
        below_min_fraction=(below / T if T > 0 else 0.0) if prop.thrust_min_N is not None else None,
        node_error_max_deg=max((a.node_error_max_deg for a in arcs), default=0.0),
        node_error_limit_deg=req.node_error_max_deg,
        node_error_first_over_s=first_over("node_error_max_deg", "node_error_max_t_s", req.node_error_max_deg),
        inclination_error_max_deg=max((a.inclination_error_max_deg for a in arcs), default=0.0),
        inclination_error_limit_deg=req.inclination_error_max_deg,
        inclination_error_first_over_s=first_over("inclination_error_max_deg", "inclination_error_max_t_s",
                                                  req.inclination_error_max_deg),
        converged=all(a.solution.converged for a in arcs), softened_arcs=sum(a.softened for a in arcs),
        availability=(sum(a.lit_time_s for a in arcs) / T if T > 0 else 1.0) if prop.power is not None else 1.0,
        runnable_fraction=(sum(a.runnable_time_s for a in arcs) / T if T > 0 else 1.0) if prop.power is not None else 1.0,
        battery_empty_at_s=(power or {}).get("energy_balance", {}).get("empty_at_s"),
    )


def run(spec, progress) -> dict:
    progress(0.0, "building force model")
    fm = force_model_for(spec)
    x0 = initial_rotating_state(spec, fm)
    t_out = output_times(spec)
    t_end = float(t_out[-1])
    settings = control_settings(spec, fm, x0)
    cp = settings.cp
    progress = partials.converting(progress, partial(
        partials.control_histories, fm, t_end, float(np.degrees(cp[C.CP_OMEGA0])), float(np.degrees(cp[C.CP_SSRATE])),
        spec.controller.target_inclination_deg))
    sim = simulate(fm, settings, x0, t_out, t_end, progress)
    c = spec.controller
    traj = Trajectory(t=sim.t, y=sim.y[:, :6], status=sim.status, t_final=sim.t_final, y_final=sim.x_final,
                      steps=sum(a.solution.steps for a in sim.arcs),
                      rhs_evaluations=sum(a.solution.rhs_evaluations for a in sim.arcs), wall_s=sim.wall_s)
    result = trajectory_result(spec, fm, traj)
    result["status"] = sim.status
    u = sim.u   # each arc's own law (A: bang-bang if set, B: quadratic; all saturated at F_max/m(t))
    thrust = np.linalg.norm(u, axis=1) * 1000.0 * sim.mass_kg
    v_in_rot = sim.y[:, 3:6] + np.cross([0.0, 0.0, fm.omega], sim.y[:, :3])  # inertial velocity, rotating axes
    el = result["elements"]
    node_ref = np.degrees(cp[C.CP_OMEGA0] + cp[C.CP_SSRATE] * sim.t)
    dv_ms = float(sum(a.dv_true_kms for a in sim.arcs if a.solution.converged)) * 1000.0
    prop = spec.vehicle_propulsion()
    m0 = settings.vehicle.mass_kg
    m_end = sim.arcs[-1].mass_end_kg if sim.arcs else m0
    used = m0 - m_end
    T = sim.t_final
    c_ms = prop.isp_s * STANDARD_GRAVITY_M_S2
    peak_arc = max(sim.arcs, key=lambda a: a.thrust_peak_N) if sim.arcs else None
    peak = peak_arc.thrust_peak_N if peak_arc else 0.0
    mean = used * c_ms / T if T > 0 else 0.0     # ∫F dt = c (m0 − m1): exact from the integrated Δv
    if prop.power is not None and prop.power["isp_follows_power"]:      # c varies: ∫F dt from the dense samples
        mean = sum(a.impulse_Ns for a in sim.arcs) / T if T > 0 else 0.0
    on_time = sum(a.on_time_s for a in sim.arcs)
    dense = {"t_s": [], "thrust_N": [], "mass_kg": [], "arc": [], "thrust_available_N": []}
    for k, a in enumerate(sim.arcs):
        if np.isfinite(prop.thrust_max_N):
            dense["thrust_available_N"] += (prop.thrust_max_N * a.dense_power_factor).tolist()
        dense["t_s"] += a.dense_t.tolist()
        dense["thrust_N"] += a.dense_thrust_N.tolist()
        dense["mass_kg"] += a.dense_mass_kg.tolist()
        dense["arc"] += [k] * len(a.dense_t)
    power = _power_result(sim, prop, result.get("lighting"))
    feas = _feasibility(spec, fm, x0, sim, prop, peak_arc, used, dv_ms, on_time, power)
    result.update({
        "u_rotating_kms2": u.tolist(),
        "u_rtn_kms2": _rtn(sim.y[:, :3], v_in_rot, u).tolist(),
        "thrust_N": thrust.tolist(),
        "costates": sim.y[:, 6:12].tolist(),
        "dv_cumulative_ms": (sim.y[:, 12] * 1000.0).tolist(),
        "node_error_deg": _wrap_deg(np.asarray(el["raan_deg"]) - node_ref).tolist(),
        "inclination_error_deg": (np.asarray(el["i_deg"]) - c.target_inclination_deg).tolist(),
        "modes": [{"t0_s": a.t0_s, "t1_s": a.t1_s, "mode": a.mode, "reason": a.reason,
                   "latitude_start_deg": a.latitude_start_deg, "latitude_end_deg": a.latitude_end_deg}
                  for a in sim.arcs],
        "arcs": [{"t0_s": a.t0_s, "t1_s": a.t1_s, "mode": a.mode, "iterations": a.solution.iterations,
                  "residual_history": a.solution.residual_history, "wall_s": a.solution.wall_s,
                  "converged": a.solution.converged, "integrations": a.solution.integrations,
                  "steps": a.solution.steps, "dv_ms": a.dv_kms * 1000.0, "message": a.solution.message,
                  "continuation": a.solution.extra.get("continuation"),
                  "mass_start_kg": a.mass_start_kg, "mass_end_kg": a.mass_end_kg,
                  "thrust_peak_N": a.thrust_peak_N, "thrust_peak_t_s": a.thrust_peak_t_s, "cap_bound": a.cap_bound,
                  "softened": a.softened, "terminal_reached_fraction": a.terminal_reached_fraction,
                  "plane_error_end_deg": a.plane_error_end_deg}
                 for a in sim.arcs],
        "dv_ms": dv_ms,
        "mass_kg": sim.mass_kg.tolist(),
        "propellant_used_kg": (m0 - sim.mass_kg).tolist(),
        "thrust_dense": dense,
        "propellant_kg": used,
        "thrust_mean_N": mean,
        "thrust_max_N": peak,
        "thrust_max_t_s": peak_arc.thrust_peak_t_s if peak_arc else None,
        "thrust_cap_N": settings.vehicle.thrust_cap_N,
        "thrust_on_fraction": _fraction(thrust, settings.vehicle.thrust_cap_N, above=True),
        "thrust_off_fraction": _fraction(thrust, settings.vehicle.thrust_cap_N, above=False),
        "feasibility": feas,
        "power": power,
        "b_windows_moved": sim.b_windows_moved,
        "propulsion": prop.as_dict() | {"thrust_max_N": prop.thrust_max_N if np.isfinite(prop.thrust_max_N) else None},
        "conventions": {
            "u_unit": c.u_unit, "h_frame": c.h_frame, "node_error": c.node_error, "partials": c.partials,
            "solver": c.solver, "terminal_target": c.terminal.target, "thrust_profile": c.thrust_profile,
            "bang_bang_epsilon": c.bang_bang_epsilon if c.thrust_profile == "bang-bang" else None,
            "node_reference": "Ω_0 = initial inertial node; reference Ω_0 + Ω̇_ss t (inertial), eq 4.46 in the "
                              "rotating frame",
            "stm_jacobian": "variational equations with the central-body third derivative; harmonics' third "
                            "derivatives omitted (Newton Jacobian only)",
        },
    })
    result["units"].update(CONTROL_UNITS)
    light = result.get("lighting") or {}
    if light.get("beta_deg"):   # a Sun-synchronous orbit keeps its initial β: the target beside the achieved one
        light["beta_target_deg"] = light["beta_deg"][0]
        light["beta_drift_max_deg"] = float(np.max(np.abs(np.asarray(light["beta_deg"]) - light["beta_deg"][0])))
    hp = result["periapsis_alt_km"]
    n_conv = sum(a.solution.converged for a in sim.arcs)
    result["summary"] = {
        "duration_days": sim.t_final / SECONDS_PER_DAY, "arcs": len(sim.arcs), "arcs_converged": n_conv,
        "iterations_mean": float(np.mean([a.solution.iterations for a in sim.arcs])) if sim.arcs else 0.0,
        "node_change_deg": float(np.unwrap(np.radians(el["raan_deg"]))[-1] - np.radians(el["raan_deg"][0])) * 180 / np.pi
        if el["raan_deg"] else None,
        "node_error_max_deg": feas["node_error_max_deg"],
        "inclination_error_max_deg": feas["inclination_error_max_deg"],
        "periapsis_alt_start_km": hp[0] if hp else None, "periapsis_alt_end_km": hp[-1] if hp else None,
        "dv_ms": dv_ms, "thrust_mean_N": result["thrust_mean_N"], "thrust_max_N": result["thrust_max_N"],
        "solver_wall_s": sim.wall_s, "thrust_max_t_s": result["thrust_max_t_s"],
        "mass_end_kg": m_end, "propellant_kg": used, "verdict": feas["verdict"],
        "thrust_floor_N": feas["thrust_floor_N"], "dv_floor_ms": feas["dv_floor_ms"],
        "propellant_per_year_kg": feas["propellant_per_year_kg"],
        "thrust_on_fraction": result["thrust_on_fraction"], "thrust_off_fraction": result["thrust_off_fraction"],
    }
    progress(1.0, sim.status)
    return result
