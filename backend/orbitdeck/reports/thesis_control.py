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
    cases["5.3 combined (Fig 5.18)"] = _summary(_run("thesis-fig-5.18-combined"))
    days = 2.0 if quick else 50.0
    for name in ("thesis-fig-5.22-50-day", "thesis-fig-5.22-50-day-controllable-B", "control-50-day-well-posed"):
        cases[f"5.4 {name} ({days:g} d)"] = _summary(_run(name, duration_days=days))

    thesis = {
        "5.1 node-only (Table 5.1)": "3 iterations; node +≈0.03° in 0.03 d; max |u| < 2e-5 km/s²; u3 two orders below u1, u2",
        "case study 1 w3=1 (Fig 5.4)": "≈25 N mean, node tightly held",
        "case study 1 w3=20 (Fig 5.8)": "< 0.7 N mean, node off the Sun-synchronous path by ≈0.1°",
        "5.2 inclination-only (Table 5.2)": "inclination within ≈0.001° of 90°",
        "case study 2 w3=17 (Fig 5.17)": "0.7 N mean (≈21 N less than w3 = 1), inclination variation +≈0.04°",
        "Fig 5.12 85°→90° (B 0.05 d, then A)": "5° corrected in 0.05 d, then held",
        "Fig 4.1 15° in 144 min (B full state)": "corrected after 3 iterations",
        "5.3 combined (Fig 5.18)": "incl ≈0.05°, node ≈0.1° off; accelerations 10× single-element; ≈400 N more",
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
        "4. **Controller B at equator crossings (full terminal state).** Near the equator the node cannot be moved by "
        "out-of-plane thrust (dΩ/dt ∝ sin θ ≤ sin 10°), so the thesis' full-state target makes each B arc buy the "
        "residual node error at the worst place: tens of N and ~km/s of Δv over 50 days. Targeting only the "
        "controllable element (inclination at the equator, node at the poles: 'controllable-B' rows) cuts this by "
        "an order of magnitude; the thesis' ≈0.76 N maximum over 50 days is not reached with its stated B.",
        "5. **Fig 4.1 / 5.12 orbits.** The thesis does not give the elements of these runs; we use Table 5.1/5.2 "
        "elements with i = 75°/85° (preset notes). Our Controller B needs more Newton iterations (≈7) than the "
        "thesis' 3 for 15°; the residual tolerance (1e-5 km, 1e-8 km/s) may be tighter than theirs (not stated).",
        "6. **Periapsis decay** over 50 days follows the uncontrolled trajectory (thesis: ≈−40 km, controlled = "
        "uncontrolled) — out-of-plane thrust does not change a, e.",
        "7. **Scheduler.** B windows are placed by a two-body prediction of the argument of latitude at which the "
        "spacecraft reaches ±10° latitude; the latitudes actually reached are in each result's `modes` "
        "(typically within 0.05°). Inside the inclination-only windows B sits around the poles (§4.6 rule); the "
        "thesis' §5.4.1 sentence says 'equator crossings rather than pole crossings', which contradicts §4.6.",
        "",
        "Costates: the thesis presets use the point-mass partials 4.37-4.39 (the thesis); the well-posed preset uses "
        "the full gravity gradient. Both appear in each result's `conventions`.",
    ]
    path = out_dir / "thesis_control.md"
    path.write_text("\n".join(md) + "\n")
    (out_dir / "thesis_control.json").write_text(json.dumps({"cases": cases, "thesis": thesis, "quick": quick},
                                                            indent=1))
    return path
