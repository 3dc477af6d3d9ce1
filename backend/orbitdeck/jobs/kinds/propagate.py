"""``"kind": "propagate"``: a lunar orbit propagated in the rotating selenographic frame.

The job layer's edge: degrees and days from the spec become rad and s here, once; results go
back out with units in their names.
"""

from __future__ import annotations

import numpy as np

from orbitdeck.jobs import partials
from orbitdeck.physics import shadow
from orbitdeck.physics.constants import MOON_RADIUS_KM, SECONDS_PER_DAY
from orbitdeck.physics.elements import cartesian_to_elements, elements_to_cartesian, periapsis_altitude_km
from orbitdeck.physics.force_model import ForceModel, build_force_model
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.physics.timescales import utc_iso_to_jd_tdb
from orbitdeck.propagation.event_config import EventConfig
from orbitdeck.propagation.propagate import Trajectory, propagate

UNITS = {
    "t_s": "s since epoch", "r_inertial_km": "km", "v_inertial_kms": "km/s", "r_rotating_km": "km",
    "v_rotating_kms": "km/s", "elements.a_km": "km", "elements.e": "-", "elements.*_deg": "deg",
    "lighting.shadow_fraction": "- (0 sunlit … 1 umbra)", "lighting.beta_deg": "deg (Sun above the orbit plane)",
    "lighting.ltan_h": "h (local solar time of the ascending node)", "lighting.eclipses": "s (entry, exit, duration)",
    "raan_rotating_deg": "deg", "latitude_deg": "deg", "longitude_deg": "deg", "periapsis_alt_km": "km",
    "earth_dir_rotating": "unit vector", "sun_dir_rotating": "unit vector",
}


def force_model_for(spec) -> ForceModel:
    p = spec.perturbations
    return build_force_model(
        str(model_path(spec.gravity.model)), spec.gravity.degree, spec.gravity.order,
        utc_iso_to_jd_tdb(spec.epoch), spec.duration_days * SECONDS_PER_DAY,
        earth=p.earth, sun=p.sun, ephemeris=p.ephemeris, rotation=p.rotation,
    )


def initial_rotating_state(spec, fm: ForceModel) -> np.ndarray:
    """The spec's initial state as [r, v] in the rotating frame at t = 0 (thesis App. B: the
    inertial axes are the rotating axes at the epoch, so only the velocity differs, by ω × r)."""
    init = spec.initial
    if init.elements is not None:
        el = init.elements
        r, v = elements_to_cartesian(el.a_km, el.e, np.radians(el.i_deg), np.radians(el.raan_deg),
                                     np.radians(el.argp_deg), np.radians(el.nu_deg), fm.mu)
    else:
        r, v = np.array(init.cartesian.r_km, dtype=float), np.array(init.cartesian.v_kms, dtype=float)
    if init.frame == "inertial":
        r, v = fm.inertial_to_rotating(0.0, r, v)
    return np.concatenate([np.ravel(r), np.ravel(v)])


def output_times(spec) -> np.ndarray:
    t_end = spec.duration_days * SECONDS_PER_DAY
    t = np.arange(0.0, t_end, spec.output_step_s)
    return np.append(t, t_end) if t[-1] < t_end else t


def event_config(spec) -> EventConfig:
    ev = spec.events
    return EventConfig(list(ev.latitudes_deg), ev.poles, list(ev.rotating_nodes_deg), MOON_RADIUS_KM)


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _event_records(traj: Trajectory) -> list[dict]:
    out = []
    for e in traj.events:
        s = np.array(e["state"])
        r, v = s[:3], s[3:6]
        rec = {"type": e["type"], "t_s": e["t_s"], "value_deg": e["value_deg"]}
        if e["type"] == "latitude":
            rec["direction"] = "ascending" if v[2] * (r @ r) - r[2] * (r @ v) > 0 else "descending"
        elif e["type"] == "pole":
            rec["direction"] = "north" if r[2] > 0 else "south"
            rec["latitude_deg"] = float(np.degrees(np.arcsin(r[2] / np.linalg.norm(r))))
        out.append(rec)
    return out


def lighting_result(spec, fm: ForceModel, t, r_rot, v_rot, r_in, v_in) -> dict:
    """Shadows (Moon and Earth), eclipses, β angle and local solar time of the ascending node (physics/shadow.py)."""
    model = getattr(spec, "shadow_model", "conical")
    if not len(t):
        return {"model": model, "shadow_fraction": [], "beta_deg": [], "ltan_h": [], "eclipses": [],
                "shadow_time_fraction": 0.0}
    light = shadow.lighting(t, r_rot, v_rot, fm.earth_position, fm.sun_position, conical=model == "conical")
    sun_in = fm.rotating_to_inertial(t, fm.sun_position(t), np.zeros((len(t), 3)))[0]
    beta = shadow.beta_angle_deg(r_in, v_in, sun_in)
    return {
        "model": model,
        "radii_km": {"sun": shadow.SUN_RADIUS_KM, "earth": shadow.EARTH_RADIUS_KM, "moon": shadow.MOON_RADIUS_SHADOW_KM},
        "shadow_fraction": light["fraction_at_samples"].tolist(),
        "beta_deg": beta.tolist(),
        "ltan_h": shadow.ltan_hours(r_in, v_in, sun_in).tolist(),
        "eclipses": light["eclipses"],
        "shadow_time_fraction": light["shadow_time_fraction"],
    }


def trajectory_result(spec, fm: ForceModel, traj: Trajectory) -> dict:
    """The common result keys of every lunar job (the control kind adds its own)."""
    t = traj.t
    y = traj.y
    r_rot, v_rot = y[:, :3], y[:, 3:6]
    r_in, v_in = fm.rotating_to_inertial(t, r_rot, v_rot)
    a, e, i, raan, argp, nu = cartesian_to_elements(r_in, v_in, fm.mu)
    # Node longitude of the (inertial) orbit plane measured in the rotating frame: Ω_R
    h_rot = np.einsum("nij,nj->ni", fm.inertial_to_rotating_matrices(t), np.cross(r_in, v_in))
    raan_rot = np.mod(np.degrees(np.arctan2(h_rot[:, 0], -h_rot[:, 1])), 360.0)
    rn = np.linalg.norm(r_rot, axis=1)
    return {
        "status": traj.status,
        "t_s": t.tolist(),
        "r_inertial_km": r_in.tolist(),
        "v_inertial_kms": v_in.tolist(),
        "r_rotating_km": r_rot.tolist(),
        "v_rotating_kms": v_rot.tolist(),
        "elements": {
            "a_km": a.tolist(), "e": e.tolist(), "i_deg": np.degrees(i).tolist(),
            "raan_deg": np.degrees(raan).tolist(), "argp_deg": np.degrees(argp).tolist(),
            "nu_deg": np.degrees(nu).tolist(),
        },
        "raan_rotating_deg": raan_rot.tolist(),
        "latitude_deg": np.degrees(np.arcsin(r_rot[:, 2] / rn)).tolist(),
        "longitude_deg": np.degrees(np.arctan2(r_rot[:, 1], r_rot[:, 0])).tolist(),
        "periapsis_alt_km": periapsis_altitude_km(a, e, MOON_RADIUS_KM).tolist(),
        "earth_dir_rotating": _unit(fm.earth_position(t)).tolist() if len(t) else [],
        "sun_dir_rotating": _unit(fm.sun_position(t)).tolist() if len(t) else [],
        "events": _event_records(traj),
        "lighting": lighting_result(spec, fm, t, r_rot, v_rot, r_in, v_in),
        "frames": {
            "rotating": "mean selenographic (thesis eq 3.10), uniform rotation ω_m"
            if fm.rotation == "mean" else "lunar principal axes from DE421 librations",
            "inertial": "rotating axes frozen at the epoch (thesis Appendix B)",
            "center": "MOON",
        },
        "gravity": {"model": spec.gravity.model, "degree": spec.gravity.degree, "order": spec.gravity.order,
                    "mu_km3_s2": fm.mu, "radius_km": fm.radius_km},
        "stats": {"steps": traj.steps, "rhs_evaluations": traj.rhs_evaluations, "integration_s": traj.wall_s,
                  "t_final_s": traj.t_final},
        "units": dict(UNITS),
    }


def run(spec, progress) -> dict:
    progress(0.0, "building force model")
    fm = force_model_for(spec)
    y0 = initial_rotating_state(spec, fm)
    t_out = output_times(spec)
    progress = partials.converting(progress, partials.lunar_converter(fm, float(t_out[-1])))
    if spec.integrator.method == "adams":
        from orbitdeck.propagation.adams import propagate_adams

        traj = propagate_adams(fm, 0.0, y0, float(t_out[-1]), t_out, spec.integrator.rtol, spec.integrator.atol_km,
                               progress=progress, events=event_config(spec))
    elif spec.integrator.method == "gauss_jackson":
        from orbitdeck.propagation.gauss_jackson import propagate_gauss_jackson

        traj = propagate_gauss_jackson(fm, 0.0, y0, float(t_out[-1]), t_out, spec.integrator.gauss_jackson_step_s(),
                                       progress=progress, events=event_config(spec),
                                       corrector=spec.integrator.gauss_jackson_corrector())
    else:
        traj = propagate(fm, 0.0, y0, float(t_out[-1]), t_out, spec.integrator.rtol, spec.integrator.atol_km,
                         progress=progress, events=event_config(spec), h_max=spec.integrator.max_step_s or 0.0)
    result = trajectory_result(spec, fm, traj)
    ig = spec.integrator
    result["stats"]["integrator"] = (
        {"method": "gauss_jackson", "corrector": ig.gauss_jackson_corrector(), "step_s": ig.gauss_jackson_step_s()}
        if ig.method == "gauss_jackson" else {"method": ig.method, "rtol": ig.rtol, "atol_km": ig.atol_km})
    hp = result["periapsis_alt_km"]
    result["summary"] = {
        "duration_days": traj.t_final / SECONDS_PER_DAY,
        "periapsis_alt_start_km": hp[0] if hp else None,
        "periapsis_alt_end_km": hp[-1] if hp else None,
        "periapsis_alt_min_km": min(hp) if hp else None,
        "steps": traj.steps,
    }
    progress(1.0, traj.status)
    return result
