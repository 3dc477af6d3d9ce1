"""Trade maps: plan the cells of a map, drive its child jobs, turn each child's result into the cell.

- ``mass-thruster``: one control child per (mass, thruster); the cell is the child's feasibility
  verdict, peak thrust / thruster maximum and propellant per year.
- ``inclination-thrust``: analytic floors vs inclination for several node-rate models
  (``control.design_space``) beside uncontrolled propagations with the full force model, whose
  fitted node rate gives a numerical floor; two check runs at the natural Sun-synchronous
  inclinations (J2 only, and the analytic model of the run's own force terms).
- ``altitude-inclination``: analytic only, computed when the request arrives.
"""

from __future__ import annotations

import copy
import math
import time

import numpy as np

from orbitdeck.control import design_space as ds
from orbitdeck.execution.store import FINISHED
from orbitdeck.execution.studies import failure_reason
from orbitdeck.execution.sweeps import set_path
from orbitdeck.jobs.specs import SpecError
from orbitdeck.jobs.specs.trade import AltitudeInclinationMap, InclinationThrustMap, MassThrusterMap, TradeRequest
from orbitdeck.physics.constants import SECONDS_PER_DAY
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.physics.gravity.readers import load_field
from orbitdeck.physics.zonal_node_rate import zonals_from_field

FEASIBILITY_KEYS = ("verdict", "thrust_peak_to_available", "propellant_per_year_kg", "thrust_peak_N",
                    "thrust_floor_N", "thrust_available_N", "dv_to_floor", "node_error_max_deg",
                    "inclination_error_max_deg", "mass_feasible_max_kg", "years_of_propellant", "propellant_used_kg")


def body_for(model: str, degree: int) -> ds.Body:
    field = load_field(str(model_path(model)), max(degree, 2))
    return ds.Body(field.mu_km3_s2, field.radius_km, zonals_from_field(field.C, degree))


def _ss_rate(base: dict) -> float:
    return math.radians(base["controller"]["sun_synchronous_rate_deg_per_day"]) / SECONDS_PER_DAY


def _orbit(base: dict, where: str) -> dict:
    el = (base.get("initial") or {}).get("elements")
    if el is None or (base.get("initial") or {}).get("frame") != "inertial":
        raise SpecError.single(f"{where}.initial", base.get("initial"),
                               "this map needs the initial orbit as inertial elements (initial.frame 'inertial', "
                               "initial.elements)")
    return el


# ---- planning ------------------------------------------------------------------------------------
def plan(request: TradeRequest, validate) -> tuple[dict, bool]:
    """(initial state, analytic?) of a map; ``validate(spec)`` refuses a bad child with a SpecError."""
    m = request.spec
    if isinstance(m, AltitudeInclinationMap):
        return _altitude_inclination(m), True
    cells = _mass_thruster_cells(m) if isinstance(m, MassThrusterMap) else _inclination_cells(m)
    for k, cell in enumerate(cells):
        try:
            validate(cell["spec"])
        except SpecError as exc:
            raise SpecError([{**e, "msg": f"cell {k} ({cell['label']}): {e['msg']}"} for e in exc.errors]) from None
    state = {"map": m.map, "cells": [{**c, "job_id": None, "status": "pending", "outcome": None, "error": None}
                                     for c in cells]}
    if isinstance(m, InclinationThrustMap):
        state["analytic"] = _inclination_analytic(m)
    if isinstance(m, MassThrusterMap):
        state["axes"] = {"masses_kg": m.masses_kg, "thrusters": [t.label for t in m.thrusters]}
    return state, False


def _mass_thruster_cells(m: MassThrusterMap) -> list[dict]:
    cells = []
    for row, t in enumerate(m.thrusters):
        for col, mass in enumerate(m.masses_kg):
            spec = copy.deepcopy(m.base)
            prop = dict(spec.get("propulsion") or {})
            prop.pop("custom", None)
            prop.update(thruster=t.thruster, count=t.count, dry_mass_kg=mass * (1.0 - m.propellant_fraction),
                        propellant_kg=mass * m.propellant_fraction)
            spec["propulsion"] = prop
            for legacy in ("spacecraft_mass_kg", "isp_s", "thrust_max_N"):
                spec["controller"][legacy] = None
            spec["name"] = f"{t.label} {mass:g} kg"
            cells.append({"label": spec["name"], "row": row, "col": col,
                          "parameters": {"thruster": t.thruster, "count": t.count, "mass_kg": mass}, "spec": spec})
    return cells


def _propagate_child(base: dict, i_deg: float, days: float) -> dict:
    spec = {k: copy.deepcopy(v) for k, v in base.items() if k not in ("controller", "propulsion", "requirements")}
    spec.update(kind="propagate", duration_days=days, output_step_s=min(120.0, days * 86400.0 / 100.0))
    set_path(spec, "initial.elements.i_deg", float(i_deg))
    spec["name"] = f"uncontrolled at i = {i_deg:.4f} deg"
    return spec


def _base_model(base: dict) -> str:
    p = base["perturbations"]
    return ds.model_name(base["gravity"]["degree"] > 2, bool(p["earth"]), bool(p["sun"]))


def _inclination_analytic(m: InclinationThrustMap) -> dict:
    base = m.base
    el = _orbit(base, "base")
    body = body_for(base["gravity"]["model"], base["gravity"]["degree"])
    incl = m.inclinations_deg.values()
    own = _base_model(base)
    models = list(dict.fromkeys([*ds.MODELS, own]))
    curves = ds.inclination_curves(body, el["a_km"], el["e"], incl, _ss_rate(base), m.mass_kg, models)
    return {"inclinations_deg": incl, "curves": curves, "run_model": own,
            "models": {k: ds.MODEL_TEXT.get(k, k) for k in models}, "a_km": el["a_km"], "e": el["e"],
            "mu_km3_s2": body.mu,
            "mass_kg": m.mass_kg, "sun_synchronous_rate_deg_per_day": base["controller"]["sun_synchronous_rate_deg_per_day"]}


def _inclination_cells(m: InclinationThrustMap) -> list[dict]:
    analytic = _inclination_analytic(m)
    cells = [{"label": f"i = {i:g} deg", "parameters": {"i_deg": i}, "check": None,
              "spec": _propagate_child(m.base, i, m.numeric_duration_days)} for i in m.numeric_inclinations_deg]
    for model in ("j2", analytic["run_model"]):
        i_ss = analytic["curves"][model]["sun_synchronous_inclination_deg"]
        if i_ss is not None and not any(c["check"] == model for c in cells):
            cells.append({"label": f"natural Sun-synchronous ({model}): i = {i_ss:.3f} deg",
                          "parameters": {"i_deg": i_ss}, "check": model,
                          "spec": _propagate_child(m.base, i_ss, m.numeric_duration_days)})
    return cells


def _altitude_inclination(m: AltitudeInclinationMap) -> dict:
    body = body_for(m.gravity_model, m.gravity_degree)
    alts, incl = m.altitudes_km.values(), m.inclinations_deg.values()
    grid = ds.altitude_inclination_map(body, alts, incl, m.eccentricity, m.model,
                                       math.radians(m.sun_synchronous_rate_deg_per_day) / SECONDS_PER_DAY, m.mass_kg)
    return {"map": m.map, "altitudes_km": alts, "inclinations_deg": incl, "mass_kg": m.mass_kg, "model": m.model,
            "model_text": ds.MODEL_TEXT.get(m.model, m.model), **grid, "cells_count": len(alts) * len(incl),
            "units": {"thrust_floor_N": f"N at {m.mass_kg:g} kg", "dv_floor_per_year_ms": "m/s per year",
                      "sun_synchronous_inclination_deg": "deg (natural node rate = Sun-synchronous rate)"},
            "outcome_text": f"analytic map of {len(alts) * len(incl)} cells"}


# ---- outcomes ------------------------------------------------------------------------------------
def fitted_node_rate_deg_per_day(t_s, raan_deg) -> float:
    """Least-squares slope of the unwrapped inertial node over the run [deg/day]."""
    t = np.asarray(t_s, dtype=float)
    node = np.degrees(np.unwrap(np.radians(np.asarray(raan_deg, dtype=float))))
    return float(np.polyfit(t, node, 1)[0]) * SECONDS_PER_DAY


def _mass_thruster_outcome(result: dict) -> dict:
    f = result.get("feasibility") or {}
    out = {k: f.get(k) for k in FEASIBILITY_KEYS}
    out["reasons"] = [r.get("text") for r in f.get("reasons", [])]
    out["status"] = result.get("status")
    return out


def _inclination_outcome(result: dict, cell: dict, analytic: dict) -> dict:
    rate = fitted_node_rate_deg_per_day(result["t_s"], result["elements"]["raan_deg"])
    ss = analytic["sun_synchronous_rate_deg_per_day"]
    i = math.radians(cell["parameters"]["i_deg"])
    v_ms = math.sqrt(analytic["mu_km3_s2"] / analytic["a_km"]) * 1000.0   # as the analytic floor: v = sqrt(mu/a0)
    need = abs(math.radians(ss - rate) / SECONDS_PER_DAY)
    curve = analytic["curves"][analytic["run_model"]]
    model_rate = float(np.interp(cell["parameters"]["i_deg"], analytic["inclinations_deg"],
                                 curve["node_rate_natural_deg_per_day"]))
    out = {"node_rate_measured_deg_per_day": rate,
           "node_rate_analytic_deg_per_day": model_rate,
           "node_rate_error_deg_per_day": rate - model_rate,
           "thrust_floor_numeric_N": 0.5 * math.pi * analytic["mass_kg"] * v_ms * abs(math.sin(i)) * need,
           "dv_floor_numeric_per_day_ms": v_ms * abs(math.sin(i)) * need * SECONDS_PER_DAY}
    if cell.get("check"):
        out["drift_minus_sun_synchronous_deg_per_day"] = rate - ss
        out["drift_to_sun_synchronous"] = rate / ss if ss else None
    return out


def _summary(state: dict) -> str:
    cells = state["cells"]
    done = sum(c["status"] == "succeeded" for c in cells)
    failed = [c for c in cells if c["status"] in ("failed", "cancelled")]
    text = f"{done} of {len(cells)} cells done"
    if failed:
        text += f"; {len(failed)} failed (first: {failed[0]['label']}: {failed[0]['error']})"
    if state["map"] == "mass-thruster":
        feasible = sum((c.get("outcome") or {}).get("verdict") == "feasible" for c in cells)
        text += f"; {feasible} feasible"
    return text


# ---- the driver ----------------------------------------------------------------------------------
def drive_trade(children, request: dict, state: dict, save) -> None:
    """Submit every cell not yet submitted, then record each cell as its child finishes."""
    cells = state["cells"]
    analytic = state.get("analytic")

    def progress(jobs=None) -> float:
        total = 0.0
        for c in cells:
            if c["status"] in FINISHED:
                total += 1.0
            elif jobs and c["job_id"] in jobs:
                total += 0.95 * float(jobs[c["job_id"]].get("progress") or 0.0)
        return total / max(len(cells), 1)

    for c in cells:
        if c["job_id"] is None:
            job = children.submit(c["spec"])
            c["job_id"], c["status"] = job["id"], "submitted"
            c["cached"] = bool(job.get("cached"))
            save(state, progress(), f"submitted {sum(x['job_id'] is not None for x in cells)} of {len(cells)} cells")

    pending = {c["job_id"]: c for c in cells if c["status"] not in FINISHED}
    last_save = [0.0]

    def on_poll(jobs: dict) -> None:
        changed = False
        for job_id, job in jobs.items():
            c = pending.get(job_id)
            if c is None or job["status"] not in FINISHED:
                continue
            del pending[job_id]
            changed = True
            if job["status"] == "succeeded":
                try:
                    result = children.result(job_id)
                    c["outcome"] = (_mass_thruster_outcome(result) if state["map"] == "mass-thruster"
                                    else _inclination_outcome(result, c, analytic))
                    c["status"] = "succeeded"
                except Exception as exc:   # result gone or unreadable: the cell says so
                    c["status"], c["error"] = "failed", f"result unreadable: {exc}"
            else:
                c["status"], c["error"] = job["status"], failure_reason(job)
        if changed or time.monotonic() - last_save[0] > 1.0:   # cells at once, running progress each second
            save(state, progress(jobs), _summary(state))
            last_save[0] = time.monotonic()

    if pending:
        children.wait(list(pending), on_poll)
    state["outcome_text"] = _summary(state)
