"""Thesis §4-5 reproduced: the controllers' case studies, the thesis' numbers beside ours.

Every case runs from its preset (data/presets/thesis-*.json) through the job runner, so the
report exercises exactly what a user runs. ``quick`` shortens the 50-day runs to 2 days.
Where a thesis number cannot be reached under any stated convention the report says so and why;
no constant is tuned.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job


def _run(name: str, **overrides) -> dict:
    spec = load_preset(name)
    for path, value in overrides.items():
        node = spec
        keys = path.split(".")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    return run_job(spec)


def _node_change(res) -> float:
    raan = np.unwrap(np.radians(res["elements"]["raan_deg"]))
    return float(np.degrees(raan[-1] - raan[0]))


def _summary(res) -> dict:
    u = np.asarray(res["u_rotating_kms2"])
    inc = np.asarray(res["inclination_error_deg"])
    hp = res["periapsis_alt_km"]
    arcs = res["arcs"]
    return {
        "status": res["status"],
        "iterations": [a["iterations"] for a in arcs][:6],
        "arcs": len(arcs),
        "node_change_deg": _node_change(res),
        "node_error_max_deg": float(np.abs(res["node_error_deg"]).max()),
        "inclination_error_max_deg": float(np.abs(inc).max()),
        "u_max_kms2": float(np.linalg.norm(u, axis=1).max()),
        "u3_max_kms2": float(np.abs(u[:, 2]).max()),
        "u12_max_kms2": float(np.abs(u[:, :2]).max()),
        "thrust_mean_N": res["thrust_mean_N"],
        "thrust_max_N": res["thrust_max_N"],
        "dv_ms": res["dv_ms"],
        "periapsis_change_km": hp[-1] - hp[0],
        "solver_wall_s": res["summary"]["solver_wall_s"],
    }


def _uncontrolled(name: str, days: float) -> dict:
    """The propagate kind on the same scenario fields (no controller)."""
    spec = load_preset(name)
    for k in ("controller", "title", "source", "notes"):
        spec.pop(k, None)
    spec.update({"kind": "propagate", "duration_days": days})
    return run_job(spec)


def _periapsis(res: dict, unc: dict) -> dict:
    """Periapsis altitude h_p = a(1 − e) − R (eq 5.1): change, lowest, and the largest gap to uncontrolled."""
    hp, hu = np.asarray(res["periapsis_alt_km"]), np.interp(res["t_s"], unc["t_s"], unc["periapsis_alt_km"])
    return {"start_km": float(hp[0]), "end_change_km": float(hp[-1] - hp[0]), "min_change_km": float(hp.min() - hp[0]),
            "max_gap_to_uncontrolled_km": float(np.abs(hp - hu).max()), "days": float(res["t_s"][-1]) / 86400.0}


def _compare_u(a: dict, b: dict) -> dict:
    ua, ub = np.asarray(a["u_rotating_kms2"]), np.asarray(b["u_rotating_kms2"])
    return {"max_du_kms2": float(np.abs(ua - ub).max()), "max_u_kms2": float(np.linalg.norm(ua, axis=1).max()),
            "node_change_deg": [a["summary"]["node_change_deg"], b["summary"]["node_change_deg"]],
            "dv_ms": [a["dv_ms"], b["dv_ms"]], "solver_wall_s": [a["summary"]["solver_wall_s"],
                                                                 b["summary"]["solver_wall_s"]],
            "iterations": [a["arcs"][0]["iterations"], b["arcs"][0]["iterations"]]}


def generate(out_dir: Path, quick: bool = False) -> Path:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cases: dict[str, dict] = {}
    cases["5.1 node-only (Table 5.1)"] = _summary(_run("thesis-table-5.1-node-only"))
    cases["5.1 node-only, u in km/s² as printed"] = _summary(
        _run("thesis-table-5.1-node-only", **{"controller.u_unit": "km/s^2", "controller.solver": "stm",
                                              "controller.max_iterations": 6}))
    for w3, fig in zip((1, 3, 7, 12, 20), ("5.4", "5.5", "5.6", "5.7", "5.8")):
        cases[f"case study 1 w3={w3} (Fig {fig})"] = _summary(_run(f"thesis-fig-{fig}-node-w3-{w3}"))
    cases["5.1 node-only, inertial h"] = _summary(_run("thesis-table-5.1-node-only",
                                                       **{"controller.h_frame": "inertial"}))
    cases["5.2 inclination-only (Table 5.2)"] = _summary(_run("thesis-table-5.2-inclination-only"))
    for w3, fig in zip((1, 5, 8, 12, 17), ("5.13", "5.14", "5.15", "5.16", "5.17")):
        cases[f"case study 2 w3={w3} (Fig {fig})"] = _summary(_run(f"thesis-fig-{fig}-inclination-w3-{w3}"))
    cases["Fig 5.12 85°→90° (B 0.05 d, then A)"] = _summary(_run("thesis-fig-5.12-inclination-correction"))
    cases["Fig 4.1 15° in 144 min (B full state)"] = _summary(_run("thesis-fig-4.1-15deg-correction"))
    cases["Fig 4.1 15° in 144 min (B plane only)"] = _summary(_run("thesis-fig-4.1-15deg-correction",
                                                                   **{"controller.terminal.target": "plane"}))
    cases["5.3 combined (Fig 5.18)"] = _summary(_run("thesis-fig-5.18-combined"))
    cases["§7a bang-bang 0.5 N (Table 5.1)"] = _summary(_run("control-bang-bang-node-only"))
    cases["§7a bang-bang A arcs 1 N, scheduled (1 d)"] = _summary(_run("control-bang-bang-scheduled"))
    cases["§7c receding-horizon LQR (Table 5.1)"] = _summary(_run("thesis-table-5.1-node-only",
                                                                 **{"controller.solver": "receding-lqr"}))
    lqr_vs_shooting = _compare_u(_run("thesis-table-5.1-node-only"),
                                 _run("thesis-table-5.1-node-only", **{"controller.solver": "receding-lqr"}))
    days = 2.0 if quick else 50.0
    uncontrolled = _uncontrolled("thesis-fig-5.22-50-day", days)
    periapsis = {"uncontrolled": _periapsis(uncontrolled, uncontrolled)}
    for name in ("thesis-fig-5.22-50-day", "thesis-fig-5.22-50-day-controllable-B", "control-50-day-well-posed",
                 "control-inplane-periapsis-hold"):
        d = min(days, 10.0) if name == "control-inplane-periapsis-hold" else days
        res = _run(name, duration_days=d)
        cases[f"5.4 {name} ({d:g} d)"] = _summary(res)
        periapsis[f"{name} ({d:g} d)"] = _periapsis(res, uncontrolled)

    thesis = {
        "5.1 node-only (Table 5.1)": "3 iterations; node +≈0.03° in 0.03 d; max |u| < 2e-5 km/s²; u3 two orders below u1, u2",
        "case study 1 w3=1 (Fig 5.4)": "≈25 N mean, node tightly held",
        "case study 1 w3=20 (Fig 5.8)": "< 0.7 N mean, node off the Sun-synchronous path by ≈0.1°",
        "5.2 inclination-only (Table 5.2)": "inclination within ≈0.001° of 90°",
        "case study 2 w3=17 (Fig 5.17)": "0.7 N mean (≈21 N less than w3 = 1), inclination variation +≈0.04°",
        "Fig 5.12 85°→90° (B 0.05 d, then A)": "5° corrected in 0.05 d, then held",
        "Fig 4.1 15° in 144 min (B full state)": "corrected after 3 iterations",
        "Fig 4.1 15° in 144 min (B plane only)": "(not in the thesis: i and Ω only at tf)",
        "§7a bang-bang A arcs 1 N, scheduled (1 d)": "(not in the thesis: min-fuel A arcs, quadratic B arcs)",
        "5.3 combined (Fig 5.18)": "incl ≈0.05°, node ≈0.1° off; accelerations 10× single-element; ≈400 N more",
        "5.4 thesis-fig-5.22-50-day (50 d)": "node +≈50°, incl within ≈0.3°, max ≈0.76 N, periapsis −≈40 km = uncontrolled",
    }
    rows = ["| case | thesis | status | iterations | node Δ [deg] | node err max [deg] | incl err max [deg] | "
            "max |u| [km/s²] | u3/u12 | thrust mean / max [N] | Δv [m/s] | periapsis Δ [km] |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in cases.items():
        ratio = s["u3_max_kms2"] / s["u12_max_kms2"] if s["u12_max_kms2"] > 0 else float("nan")
        rows.append(
            f"| {name} | {thesis.get(name, '')} | {s['status'][:40]} | {s['iterations']} | {s['node_change_deg']:.4f} | "
            f"{s['node_error_max_deg']:.4f} | {s['inclination_error_max_deg']:.4f} | {s['u_max_kms2']:.2e} | "
            f"{ratio:.1e} | {s['thrust_mean_N']:.3g} / {s['thrust_max_N']:.3g} | {s['dv_ms']:.3g} | "
            f"{s['periapsis_change_km']:.1f} |")
    prow = ["| run | days | h_p start [km] | h_p end − start [km] | lowest − start [km] | max |controlled − uncontrolled| [km] |",
            "|---|---|---|---|---|---|"]
    for name, p in periapsis.items():
        prow.append(f"| {name} | {p['days']:.3g} | {p['start_km']:.1f} | {p['end_change_km']:.1f} | "
                    f"{p['min_change_km']:.1f} | {p['max_gap_to_uncontrolled_km']:.1f} |")
    c = lqr_vs_shooting
    md = [
        "# Thesis §4-5 (Harl 2007, seed 000): optimal low-thrust control, reproduced",
        "",
        "Generated by `orbitdeck report thesis-control`" + (" (quick: 50-day runs shortened to 2 days)." if quick else "."),
        "LP165P 25×25, analytic ephemeris, mean rotation, Earth and Sun on, 1000 kg, Isp 3000 s. "
        "Node error: inertial node minus Ω_0 + 0.9856°/day·t; inclination error: inertial i − 90°.",
        "",
        *rows,
        "",
        "## Differences explained",
        "",
        "1. **Unit of u in the cost.** With u in km/s² (as printed, eqs 3.30, 4.30) the linearized Hamiltonian system "
        "has rates ±b·sqrt(w2/w3), b = sin Ω·(r/h)·sin θ ≈ 0.43 s/km·sin θ, i.e. growth ≈ exp(0.43·2592·0.6) ≈ exp(700) "
        "over 0.03 day: single shooting from λ(t0) = 0 cannot converge (row 'u in km/s² as printed': the run ends "
        "with a diagnostic). The thesis reports convergence in 3 iterations, which needs rates ~1e-3 s⁻¹, i.e. a "
        "control weight ~10⁶ larger: u in m/s². With m/s² the TPBVP converges in 1-3 iterations and the node turns "
        "by ≈0.025-0.03° in 0.03 day as in the thesis.",
        "2. **Thrust levels of the w3 studies are not reached under any stated convention.** The thesis' 25 N mean at "
        "w3 = 1 (max |u| < 2e-5 km/s²) is the level needed to cancel the kinematic wobble of h = r × v_rotating "
        "(amplitude ω_m r²/h ≈ 0.17°, at twice the orbital rate, ≈1e-5 km/s²); it arises only in the tight-tracking "
        "limit (km/s² weights), where the TPBVP is not solvable by the thesis' method (point 1). With m/s² weights "
        "our thrust is 0.1-1 N and falls with w3 as in the thesis (the trend is reproduced, the absolute level is not). "
        "We do not rescale w3 to match.",
        "3. **Frame of h.** With the rotating-frame h the controller tracks the rotating-h node, which differs from the "
        "inertial node by up to ±0.09° (and a rotating-h inclination 0.14° off the inertial one at t0); tighter "
        "control then moves the *inertial* node and inclination away from their targets (row 'inertial h' shows the "
        "well-posed alternative). This is why our inclination-only runs hold the inertial inclination to ≈0.01-0.05° "
        "rather than the thesis' ≈0.001°: the thesis' plotted inclination frame is not stated.",
        "4. **Maximum thrust of the 50-day runs (thesis ≈0.76 N).** Every sample above ≈2 N is inside a Controller B "
        "arc. (a) *Thesis full-state B at equator crossings* (71.4 N, 5.7 of 7.5 km/s Δv): the target x(tf) lies on the "
        "Sun-synchronous plane, which at the equator passes r·δΩ cross-track of the spacecraft, so B must TRANSLATE it "
        "by ≈1837 km·δΩ in T ≈ 381 s. The rest-to-rest double-integrator estimate 6 rδΩ/T² gives 66 N for the worst "
        "entry error δΩ = 0.05°; the measured peaks are 1.16× that estimate (median over 755 arcs) and Δv correlates "
        "with |δΩ| (r = 0.82). The thesis' 0.76 N would need δΩ ≲ 0.0006° at every equator entry, a tracking our "
        "Controller A (or the thesis' own Fig 5.8, ≈0.1°) does not have; not a code defect, a property of that target. "
        "(b) *Controllable B* (72.3 N before this fix): the first pole-crossing B of each inclination-only window "
        "targeted the node and paid, in one 390-s arc, the ≈1° node error accumulated while the cos-form gradient "
        "faded (effective weight w2 sin²β, β → 4°): 25 m/s ≥ the impulsive minimum v·δΩ = 28 m/s·(δΩ/1°). That "
        "window's regime does not control the node, so B now coasts over the poles there (72.3 → 7.35 N; node error "
        "max 0.99° → 1.79°, Δv 2.03 → 2.12 km/s). The remaining 7.35 N is the first equator B after a window, "
        "bringing the inertial inclination back over the ≈0.1° by which rotating-h tracking offsets it. "
        "(c) *Well-posed* (6.30 N before): the run ended 112 s into a 394-s B window and the stub was solved with "
        "the whole window's target at its own end; B arcs are now solved to their window end (6.30 → 2.87 N).",
        "5. **Fig 4.1 / 5.12 orbits.** The thesis does not give the elements of these runs; we use Table 5.1/5.2 "
        "elements with i = 75°/85° (preset notes). Our Controller B needs more Newton iterations (≈7) than the "
        "thesis' 3 for 15°; the residual tolerance (1e-5 km, 1e-8 km/s) may be tighter than theirs (not stated). "
        "The plane-only target (i and Ω at tf, λ(tf) = Ψ_xᵀν on the four free directions) costs less: it minimizes "
        "the same ∫|u|² over a set that contains the full-state target (here also less Δv; Δv ≤ is not guaranteed "
        "for the energy cost, e.g. 5° in 72 min: 185.1 vs 184.5 m/s with lower ∫|u|²). The price is the in-plane state it leaves free: periapsis −27 km vs −1.7 km (last "
        "column). Newton from λ(t0) = 0 stalls "
        "on it (the free directions turn with the terminal plane; 17 damped iterations for 15°, none for 20°), so "
        "B solves it by continuation of the target plane from the uncontrolled arc's own (s = 0) to the reference "
        "(s = 1), tangent predictor, halved steps on failure; the iterations column counts all of them.",
        "6. **Periapsis decay** (table below, osculating h_p = a(1 − e) − R, eq 5.1, vs the propagate kind on the same "
        "scenario): the uncontrolled orbit loses ≈17 km by day 50 (≈26 km at its lowest), not the thesis' ≈40 km; the "
        "gap is in the uncontrolled propagation itself (same initial elements, 25×25), not in the control. 'Same decay "
        "as uncontrolled' holds for the well-posed run only at the end (end h_p within ≈1 km of uncontrolled; the osculating curves differ by up to ≈13 km in between, last column). The thesis-convention "
        "runs end ≈8 km (full-state B) and ≈14 km (controllable B) lower; their B arcs and rotating-h A arcs thrust "
        "partly in-plane (the full-state target translates the position, point 4), which we have not separated "
        "further. The in-plane hold (beyond the thesis, w_a = w_e = 1) keeps h_p within ≈1-2 km of its start.",
        "7. **Scheduler.** B windows are placed by a two-body prediction of the argument of latitude at which the "
        "spacecraft reaches ±10° latitude; the latitudes actually reached are in each result's `modes` "
        "(typically within 0.05°). Inside the inclination-only windows B sits around the poles (§4.6 rule); the "
        "thesis' §5.4.1 sentence says 'equator crossings rather than pole crossings', which contradicts §4.6.",
        "8. **Beyond the thesis.** §7a bang-bang: minimum-fuel cost w3|u| with the thrust off or at 0.5 N, switched by "
        "|λ_v| vs w3 (smoothed, ε continued 1 → 0.01); §7b in-plane weights: see the periapsis table; §7c receding-"
        f"horizon LQR about the uncontrolled orbit (no costate guess, no Newton) vs shooting on Table 5.1: max |Δu| "
        f"{c['max_du_kms2']:.2e} km/s² of max |u| {c['max_u_kms2']:.2e} km/s², node change {c['node_change_deg'][0]:.5f}° "
        f"(shooting, {c['iterations'][0]} iterations) vs {c['node_change_deg'][1]:.5f}° (LQR), Δv "
        f"{c['dv_ms'][0]:.4f} vs {c['dv_ms'][1]:.4f} m/s, wall {c['solver_wall_s'][0]:.2f} vs {c['solver_wall_s'][1]:.2f} s. "
        "The LQ expansion neglects λᵀ∂²f/∂x² and higher cost curvature, hence the small difference. With u in km/s² "
        "(as printed) the Riccati solution diverges too, so a guess-free solver does not rescue that convention.",
        "",
        "## Periapsis altitude: controlled vs uncontrolled (propagate kind, same scenario)",
        "",
        *prow,
        "",
        "Costates: the thesis presets use the point-mass partials 4.37-4.39 (the thesis); the well-posed preset uses "
        "the full gravity gradient. Both appear in each result's `conventions`.",
    ]
    path = out_dir / "thesis_control.md"
    path.write_text("\n".join(md) + "\n")
    (out_dir / "thesis_control.json").write_text(json.dumps({"cases": cases, "thesis": thesis, "quick": quick, "periapsis": periapsis,
                                                             "lqr_vs_shooting": lqr_vs_shooting},
                                                            indent=1))
    return path
