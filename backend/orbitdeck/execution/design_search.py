"""Inverse design: the controller settings that meet a requirement at the least propellant.

Every trial is a child control job (the base spec with the trial's settings, the requirement's
duration and error limits); its outcome is the propellant and the requirement margin

    margin = min over requirements of (limit − achieved) / scale

(node and inclination error: scale = the limit; periapsis band: the band's width, or the bound's
size when one-sided), and whether the run's feasibility verdict broke a limit the settings cannot
help (thruster below the physical floor, tank, duty cycle, an unconverged arc).

The search, deterministic so that a re-run replays every trial from the study's own record or the
result cache (how a design resumes after a restart):

1. a parallel scan: ``scan_points`` values of w3 on [low, high] (log10 for log variables), the
   other variables on a 3-level grid or a Latin hypercube (see ``_scan_points``), all submitted at
   once (parallel on the workers or Dask);
2. SciPy, bounded: one variable — ``minimize_scalar(method="bounded")`` on the bracket between the
   least-propellant feasible scan point and its infeasible neighbour (or, when none is feasible,
   around the best margin); several — ``minimize(method="Powell", bounds=…)`` from the best scan
   point; both on J = propellant / p_ref + 10 · max(0, −margin) + 10 · [a limit the settings cannot fix].

Best: the feasible trial (margin ≥ 0, no other limit broken) with the least propellant; none →
"no setting meets the requirement with this thruster", with the closest trial (largest margin).
"""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from orbitdeck.execution.store import FINISHED
from orbitdeck.execution.studies import failure_reason
from orbitdeck.execution.sweeps import set_path
from orbitdeck.jobs.specs.trade import VARIABLE_PATHS, DesignRequest

PENALTY = 10.0
REQUIREMENT_LIMITS = ("node error", "inclination error")   # verdict reasons the margin already measures


class _Budget(Exception):
    """max_trials reached: the optimizer stops where it is."""


def trial_spec(req: DesignRequest, values: dict[str, float]) -> dict:
    spec = copy.deepcopy(req.base)
    r = req.requirements
    spec["duration_days"] = r.duration_days
    spec.setdefault("requirements", {})
    spec["requirements"]["node_error_max_deg"] = r.node_error_max_deg
    spec["requirements"]["inclination_error_max_deg"] = r.inclination_error_max_deg
    for name, value in values.items():
        set_path(spec, VARIABLE_PATHS[name], float(value))
    spec["name"] = "design trial " + ", ".join(f"{k}={v:.6g}" for k, v in values.items())
    return spec


def trial_outcome(req: DesignRequest, result: dict) -> dict:
    """Propellant, achieved errors, the margin and the limits no setting fixes, from a child's result."""
    f = result.get("feasibility") or {}
    r = req.requirements
    node, incl = float(f.get("node_error_max_deg") or 0.0), float(f.get("inclination_error_max_deg") or 0.0)
    margins = {"node_error": (r.node_error_max_deg - node) / r.node_error_max_deg,
               "inclination_error": (r.inclination_error_max_deg - incl) / r.inclination_error_max_deg}
    hp = [x for x in result.get("periapsis_alt_km") or [] if x is not None]
    hp_min, hp_max = (min(hp), max(hp)) if hp else (None, None)
    lo, hi = r.periapsis_alt_min_km, r.periapsis_alt_max_km
    scale = (hi - lo) if (lo is not None and hi is not None) else max(abs(lo if lo is not None else hi or 0.0), 10.0)
    if lo is not None and hp_min is not None:
        margins["periapsis_min"] = (hp_min - lo) / scale
    if hi is not None and hp_max is not None:
        margins["periapsis_max"] = (hi - hp_max) / scale
    blocking = [x.get("text") for x in f.get("reasons", []) if x.get("limit") not in REQUIREMENT_LIMITS]
    margin = min(margins.values())
    return {"propellant_kg": float(f.get("propellant_used_kg") or 0.0),
            "propellant_per_year_kg": f.get("propellant_per_year_kg"), "dv_ms": f.get("dv_ms"),
            "thrust_peak_N": f.get("thrust_peak_N"), "node_error_max_deg": node, "inclination_error_max_deg": incl,
            "periapsis_alt_min_km": hp_min, "periapsis_alt_max_km": hp_max, "margins": margins, "margin": margin,
            "blocking": blocking, "meets": margin >= 0.0 and not blocking, "status": result.get("status")}


class Search:
    """The trials of one design: normalized coordinates x ∈ [0, 1]^d ↔ settings, evaluated as child jobs."""

    def __init__(self, req: DesignRequest, children, state: dict, save):
        self.req = req
        self.children = children
        self.state = state
        self.save = save
        self.names = ["w3"] + sorted(n for n in req.variables if n != "w3")
        self.trials: list[dict] = state.setdefault("trials", [])
        self.evaluations = 0     # trials used by this run of the search (replayed ones count too)
        self.p_ref = 1.0

    def values(self, x) -> dict[str, float]:
        out = {}
        for name, xi in zip(self.names, np.clip(np.asarray(x, dtype=float), 0.0, 1.0)):
            v = self.req.variables[name]
            if v.log:
                out[name] = float(10 ** (math.log10(v.low) + xi * (math.log10(v.high) - math.log10(v.low))))
            else:
                out[name] = float(v.low + xi * (v.high - v.low))
        return out

    @staticmethod
    def _key(values: dict) -> str:
        return ",".join(f"{k}={values[k]:.12g}" for k in sorted(values))

    def _progress(self) -> float:
        return min(0.99, self.evaluations / self.req.max_trials)

    def evaluate(self, xs: list, stage: str) -> list[dict]:
        """Run (or replay) the trials at ``xs`` together; returns their records."""
        if self.evaluations + len(xs) > self.req.max_trials:
            xs = xs[: max(self.req.max_trials - self.evaluations, 0)]
            if not xs:
                raise _Budget()
        records = []
        for x in xs:
            values = self.values(x)
            key = self._key(values)
            rec = next((t for t in self.trials if t["key"] == key and t["status"] not in ("failed", "cancelled")), None)
            if rec is None:
                job = self.children.submit(trial_spec(self.req, values))
                rec = {"index": len(self.trials), "key": key, "stage": stage, "values": values, "x": list(map(float, x)),
                       "job_id": job["id"], "status": "submitted", "cached": bool(job.get("cached")), "outcome": None,
                       "error": None}
                self.trials.append(rec)
            records.append(rec)
            self.evaluations += 1
        self.save(self.state, self._progress(), f"{len(self.trials)} trials ({stage})")
        waiting = [r["job_id"] for r in records if r["status"] not in FINISHED]
        if waiting:
            jobs = self.children.wait(waiting)
            for r in records:
                if r["status"] in FINISHED:
                    continue
                job = jobs[r["job_id"]]
                if job["status"] == "succeeded":
                    r["outcome"] = trial_outcome(self.req, self.children.result(r["job_id"]))
                    r["status"] = "succeeded"
                else:
                    r["status"], r["error"] = job["status"], failure_reason(job)
            self.save(self.state, self._progress(), f"{len(self.trials)} trials ({stage})")
        return records

    def objective(self, rec: dict) -> float:
        o = rec.get("outcome")
        if o is None:     # a failed child: worse than any run that finished
            return 4.0 * PENALTY
        return o["propellant_kg"] / self.p_ref + PENALTY * max(0.0, -o["margin"]) + (PENALTY if o["blocking"] else 0.0)

    def f(self, x) -> float:
        return self.objective(self.evaluate([np.atleast_1d(x)], "optimizer")[0])


def _scan_points(search: Search) -> list[np.ndarray]:
    """The first batch: every w3 value of the scan; the other variables on a full 3-level grid when it
    fits in half the trial budget, else one Latin-hypercube level per w3 value (fixed permutations)."""
    req = search.req
    w3 = np.linspace(0.0, 1.0, req.scan_points)
    others = len(search.names) - 1
    cap = max(req.max_trials // 2, 2)
    if req.scan_points * 3**others <= cap:
        per = [w3] + [np.linspace(0.0, 1.0, 3)] * others
        return [np.array(p) for p in itertools.product(*per)]
    n = req.scan_points
    levels = [(np.random.default_rng(j + 1).permutation(n) + 0.5) / n for j in range(others)]
    return [np.array([w3[k], *(lv[k] for lv in levels)]) for k in range(n)]


def _refine_1d(search: Search, scan: list[dict]) -> None:
    done = sorted((r for r in scan if r.get("outcome")), key=lambda r: r["x"][0])
    if not done:
        return
    xs = [r["x"][0] for r in done]
    feasible = [k for k, r in enumerate(done) if r["outcome"]["meets"]]
    if feasible:
        k = min(feasible, key=lambda j: done[j]["outcome"]["propellant_kg"])
    else:
        k = max(range(len(done)), key=lambda j: done[j]["outcome"]["margin"])
    lo = xs[k - 1] if (not feasible and k > 0) else xs[k]
    hi = xs[k + 1] if k + 1 < len(xs) else xs[k]
    if feasible and k + 1 < len(done) and done[k + 1]["outcome"]["meets"]:
        return  # the least-propellant setting is feasible and so is its neighbour: nothing to bracket
    if hi - lo <= search.req.tolerance:
        return
    minimize_scalar(lambda x: search.f([x]), bounds=(lo, hi), method="bounded",
                    options={"xatol": search.req.tolerance * (hi - lo) + 1e-12, "maxiter": search.req.max_trials})


def _refine_nd(search: Search, scan: list[dict]) -> None:
    done = [r for r in scan if r.get("outcome")]
    if not done:
        return
    start = min(done, key=search.objective)
    minimize(search.f, np.asarray(start["x"]), method="Powell", bounds=[(0.0, 1.0)] * len(search.names),
             options={"xtol": search.req.tolerance, "ftol": 1e-4, "maxfev": search.req.max_trials})


def drive_design(children, request: dict, state: dict, save) -> None:
    req = DesignRequest.model_validate(request)
    search = Search(req, children, state, save)
    scan = search.evaluate(_scan_points(search), "scan")
    props = [r["outcome"]["propellant_kg"] for r in scan if r.get("outcome")]
    search.p_ref = max(max(props, default=1.0), 1e-9)
    try:
        (_refine_1d if len(search.names) == 1 else _refine_nd)(search, scan)
    except _Budget:
        pass
    finish(state, req)


def finish(state: dict, req: DesignRequest) -> None:
    """The outcome: the best feasible trial, or the 'no setting' answer with the closest trial."""
    trials = [t for t in state["trials"] if t.get("outcome")]
    feasible = [t for t in trials if t["outcome"]["meets"]]
    thruster = req.base["propulsion"]["thruster"]
    if feasible:
        best = min(feasible, key=lambda t: t["outcome"]["propellant_kg"])
        state["result"] = "met"
        state["best"] = best["index"]
        state["outcome_text"] = (f"meets the requirement at {best['outcome']['propellant_kg']:.4g} kg of propellant over "
                                 f"{req.requirements.duration_days:g} d with " +
                                 ", ".join(f"{k} = {v:.4g}" for k, v in best["values"].items()) +
                                 f" (margin {100 * best['outcome']['margin']:.1f} %, {len(state['trials'])} trials)")
    else:
        state["result"] = "none"
        closest = max(trials, key=lambda t: (t["outcome"]["margin"] - (1.0 if t["outcome"]["blocking"] else 0.0)),
                      default=None)
        state["best"] = None
        state["closest"] = None if closest is None else closest["index"]
        why = ""
        if closest is not None:
            o = closest["outcome"]
            why = (f"; closest: " + ", ".join(f"{k} = {v:.4g}" for k, v in closest["values"].items()) +
                   f", node error {o['node_error_max_deg']:.4g} deg, inclination error "
                   f"{o['inclination_error_max_deg']:.4g} deg (margin {100 * o['margin']:.1f} %)")
            if o["blocking"]:
                why += "; " + "; ".join(o["blocking"])
        state["outcome_text"] = f"no setting meets the requirement with this thruster ({thruster}){why}"
