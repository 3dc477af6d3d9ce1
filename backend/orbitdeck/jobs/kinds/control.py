"""``"kind": "control"``: a lunar orbiter under the thesis' optimal low-thrust controllers (§4-5).

The job layer's edge: the spec's degrees, days, N and m/s become the control layer's rad, s and
km/s² here, once; the result gets the propagate keys plus the control outputs, units in names.
"""

from __future__ import annotations

from math import radians, sqrt

import numpy as np

from orbitdeck.control import cost as C
from orbitdeck.control.controllers import ControlSettings, simulate
from orbitdeck.control.scheduler import ScheduleSettings
from orbitdeck.jobs.kinds.propagate import force_model_for, initial_rotating_state, output_times, trajectory_result
from orbitdeck.physics.constants import SECONDS_PER_DAY, STANDARD_GRAVITY_M_S2
from orbitdeck.physics.elements import cartesian_to_elements
from orbitdeck.propagation.propagate import Trajectory

U_SCALE = {"km/s^2": 1.0, "m/s^2": 1000.0}
CONTROL_UNITS = {
    "u_rotating_kms2": "km/s² (rotating-frame axes)", "u_rtn_kms2": "km/s² (radial, transverse, normal)",
    "thrust_N": "N", "thrust_mean_N": "N", "thrust_max_N": "N", "dv_ms": "m/s", "dv_cumulative_ms": "m/s",
    "propellant_kg": "kg", "costates": "λ_r [cost/km], λ_v [cost·s/km] of the cost L (see controller.u_unit)",
    "node_error_deg": "deg (inertial node − Sun-synchronous reference)", "inclination_error_deg": "deg",
}


def control_settings(spec, fm, x0) -> ControlSettings:
    c = spec.controller
    w = c.weights
    omega_m = fm.omega
    ss_rate = radians(c.sun_synchronous_rate_deg_per_day) / SECONDS_PER_DAY
    r, v = x0[:3], x0[3:] + np.cross([0.0, 0.0, omega_m], x0[:3])
    a0, e0, _i, raan0, _w, _nu = (float(q) for q in cartesian_to_elements(r, v, fm.mu))
    evec = ((v @ v - fm.mu / np.linalg.norm(r)) * r - (r @ v) * v) / fm.mu
    u_max = 0.0 if c.thrust_max_N is None else c.thrust_max_N / c.spacecraft_mass_kg / 1000.0
    cp = C.make_params(
        w1=w.w1, w2=w.w2, w3=w.w3, u_scale=U_SCALE[c.u_unit], inertial_h=c.h_frame == "inertial",
        unit_vector_node=c.node_error == "unit-vector", omega0_rad=raan0, t0_s=0.0, ss_rate_rad_s=ss_rate,
        omega_m_rad_s=omega_m, i_target_rad=radians(c.target_inclination_deg), u_max_kms2=u_max,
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
        atol_km=spec.integrator.atol_km,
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


def run(spec, progress) -> dict:
    progress(0.0, "building force model")
    fm = force_model_for(spec)
    x0 = initial_rotating_state(spec, fm)
    t_out = output_times(spec)
    t_end = float(t_out[-1])
    settings = control_settings(spec, fm, x0)
    sim = simulate(fm, settings, x0, t_out, t_end, progress)
    c = spec.controller
    traj = Trajectory(t=sim.t, y=sim.y[:, :6], status=sim.status, t_final=sim.t_final, y_final=sim.x_final,
                      steps=sum(a.solution.steps for a in sim.arcs),
                      rhs_evaluations=sum(a.solution.rhs_evaluations for a in sim.arcs), wall_s=sim.wall_s)
    result = trajectory_result(spec, fm, traj)
    result["status"] = sim.status
    cp = settings.cp
    if c.solver == "receding-lqr":
        u = -sim.y[:, 9:12] / (2.0 * cp[C.CP_W3] * cp[C.CP_USCALE] ** 2)   # the feedback law of riccati
    else:
        u = sim.u   # each arc's own law: bang-bang A arcs, quadratic B arcs
    mass = c.spacecraft_mass_kg
    thrust = np.linalg.norm(u, axis=1) * 1000.0 * mass
    _r_in, v_in = fm.rotating_to_inertial(sim.t, sim.y[:, :3], sim.y[:, 3:6])
    v_in_rot = sim.y[:, 3:6] + np.cross([0.0, 0.0, fm.omega], sim.y[:, :3])  # inertial velocity, rotating axes
    el = result["elements"]
    node_ref = np.degrees(cp[C.CP_OMEGA0] + cp[C.CP_SSRATE] * sim.t)
    dv_ms = float(sum(a.dv_kms for a in sim.arcs if a.solution.converged)) * 1000.0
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
                  "continuation": a.solution.extra.get("continuation")}
                 for a in sim.arcs],
        "dv_ms": dv_ms,
        "propellant_kg": mass * (1.0 - np.exp(-dv_ms / (c.isp_s * STANDARD_GRAVITY_M_S2))),
        "thrust_mean_N": float(thrust.mean()) if len(thrust) else 0.0,
        "thrust_max_N": float(thrust.max()) if len(thrust) else 0.0,
        "thrust_on_fraction": _fraction(thrust, c.thrust_max_N, above=True),
        "thrust_off_fraction": _fraction(thrust, c.thrust_max_N, above=False),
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
    hp = result["periapsis_alt_km"]
    n_conv = sum(a.solution.converged for a in sim.arcs)
    result["summary"] = {
        "duration_days": sim.t_final / SECONDS_PER_DAY, "arcs": len(sim.arcs), "arcs_converged": n_conv,
        "iterations_mean": float(np.mean([a.solution.iterations for a in sim.arcs])) if sim.arcs else 0.0,
        "node_change_deg": float(np.unwrap(np.radians(el["raan_deg"]))[-1] - np.radians(el["raan_deg"][0])) * 180 / np.pi
        if el["raan_deg"] else None,
        "node_error_max_deg": float(np.abs(result["node_error_deg"]).max()) if len(thrust) else None,
        "inclination_error_max_deg": float(np.abs(result["inclination_error_deg"]).max()) if len(thrust) else None,
        "periapsis_alt_start_km": hp[0] if hp else None, "periapsis_alt_end_km": hp[-1] if hp else None,
        "dv_ms": dv_ms, "thrust_mean_N": result["thrust_mean_N"], "thrust_max_N": result["thrust_max_N"],
        "solver_wall_s": sim.wall_s,
        "thrust_on_fraction": result["thrust_on_fraction"], "thrust_off_fraction": result["thrust_off_fraction"],
    }
    progress(1.0, sim.status)
    return result
