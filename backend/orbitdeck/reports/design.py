"""``orbitdeck report design``: can a thruster that exists fly the thesis' Sun-synchronous orbit?

For the thesis orbit (a = 1837.4 km, e = 0.0013, i = 90°): the physical floors (Δv and constant
thrust, ``control/feasibility.py``), the thesis' reported ≈0.76 N peak (§5.4, Figs 5.23-5.24) beside
our thesis-convention run and the floor, every catalog thruster's verdict at 1000 kg from a capped
run of its preset, and the propellant per year the runs imply. Every number printed is computed
by this run (``--quick``: 0.5-day runs instead of 5 days).
"""

from __future__ import annotations

import json
from pathlib import Path

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.propulsion import catalog
from orbitdeck.reports._common import markdown_table, write_plotly_html

THESIS_PEAK_N = 0.76       # thesis §5.4: "the maximum control force in the x and y directions is approximately 0.76 N"
PRESETS = ["thruster-nstar-dawn", "thruster-next", "thruster-bpt-4000", "thruster-busek-dual-mode-high-isp",
           "thruster-busek-dual-mode-high-thrust", "thruster-nasa-457m", "thruster-next-450kg"]


def _run(name: str, days: float) -> dict:
    spec = load_preset(name)
    spec["duration_days"] = days
    return run_job(spec)


def generate(out_dir: Path, quick: bool = False) -> Path:
    days = 0.5 if quick else 5.0
    thesis = _run("thesis-fig-5.22-50-day", min(days, 2.0))
    tf = thesis["feasibility"]
    rows, figs, data = [], [], {"days": days, "thrusters": {}}
    for name in PRESETS:
        res = _run(name, days)
        f, p = res["feasibility"], res["propulsion"]
        reasons = "; ".join(r["limit"] for r in f["reasons"]) or "—"
        rows.append([p["thruster"], p["wet_mass_kg"], p["thrust_max_N"], p["isp_s"], f["thrust_floor_N"],
                     res["thrust_max_N"], f["node_error_max_deg"], f["inclination_error_max_deg"],
                     res["propellant_kg"], f["propellant_per_year_kg"], f["mass_feasible_max_kg"], f["verdict"],
                     reasons])
        data["thrusters"][name] = {"status": res["status"], "feasibility": f, "summary": res["summary"]}
        d = res["thrust_dense"]
        figs.append({"data": [{"x": [t / 86400 for t in d["t_s"]], "y": d["thrust_N"], "type": "scattergl",
                               "mode": "lines", "name": "|F|"},
                              {"x": [0, days], "y": [p["thrust_max_N"]] * 2, "mode": "lines", "name": "thruster max",
                               "line": {"dash": "dash"}},
                              {"x": [0, days], "y": [f["thrust_floor_N"]] * 2, "mode": "lines", "name": "physical floor",
                               "line": {"dash": "dot"}}],
                     "layout": {"title": f"{p['thruster']} at {p['wet_mass_kg']:g} kg: thrust [N] vs t [d]",
                                "xaxis": {"title": "t [d]"}, "yaxis": {"title": "thrust [N]"}}})
    light_rows = []
    for name in ("power-noon-midnight-nasa-457m", "power-noon-midnight-battery-nasa-457m", "power-dawn-dusk-nasa-457m"):
        res = _run(name, days)
        f, L = res["feasibility"], res["lighting"]
        bal = (res.get("power") or {}).get("energy_balance") or {}
        light_rows.append([name, L["beta_target_deg"], L["beta_drift_max_deg"], L["shadow_time_fraction"],
                           len(L["eclipses"]), f["runnable_fraction"], f["thrust_availability"],
                           f["thrust_available_mean_N"], f["thrust_floor_when_runnable_N"],
                           bal.get("soc_min_reached", "—"), res["propellant_kg"], f["node_error_max_deg"], f["verdict"]])
        data.setdefault("lighting", {})[name] = {"lighting": {k: L[k] for k in ("beta_target_deg", "beta_drift_max_deg",
                                                                                 "shadow_time_fraction")},
                                                 "eclipses": len(L["eclipses"]), "feasibility": f,
                                                 "energy_balance": bal or None,
                                                 "summary": res["summary"]}
    floor_per_kg = tf["thrust_floor_per_kg_N"]
    strongest = max(t.thrust_max_N for t in catalog().values())
    md = [
        "# Design with real thrusters (thesis orbit, issue 10)",
        "",
        f"Runs of {days:g} days each{' (quick)' if quick else ''}; every number below is computed by this run.",
        "",
        "## The physical floor",
        "",
        f"Natural node rate of the thesis orbit: {tf['node_rate_natural_deg_per_day']:.3e} deg/day "
        f"(J2 {tf['node_rate_terms_deg_per_day']['j2']:.3e}, Earth {tf['node_rate_terms_deg_per_day']['earth']:.3e}, "
        f"Sun {tf['node_rate_terms_deg_per_day']['sun']:.3e}; all ∝ cos i, so zero for the polar orbit); the "
        f"Sun-synchronous rate asks {tf['node_rate_needed_deg_per_day']:.4f} deg/day of thrust.",
        "",
        markdown_table(["quantity", "value"], [
            ["Δv floor [m/s per day]", tf["dv_floor_per_year_ms"] / 365.25],
            ["Δv floor [m/s per year]", tf["dv_floor_per_year_ms"]],
            ["thrust floor at 1000 kg [N]", floor_per_kg * 1000.0],
            ["thrust floor per kg [N/kg]", floor_per_kg],
        ]),
        "",
        "## The thesis' peak beside ours and the floor",
        "",
        markdown_table(["", "peak thrust [N]", "ratio to the floor"], [
            ["thesis §5.4 (x, y components, Figs 5.23-5.24)", THESIS_PEAK_N, THESIS_PEAK_N / tf["thrust_floor_N"]],
            [f"ours, thesis conventions, {thesis['summary']['duration_days']:.3g} d (|F|, dense)",
             thesis["thrust_max_N"], tf["thrust_peak_to_floor"]],
        ]),
        "",
        f"Our thesis-convention run (scheduled controllers, Controller B full-state targets) peaks at "
        f"{thesis['thrust_max_N']:.4g} N (in its B arcs) and spends {tf['dv_to_floor']:.3g}× the Δv floor: "
        f"{thesis['thrust_max_N'] / strongest:.3g}× the strongest catalog thruster ({strongest:g} N). The thesis' "
        "0.76 N is read from its component plots (x̂, ŷ), not |F|. No control can hold the rate with less than "
        f"{tf['thrust_floor_N']:.3g} N at 1000 kg; the capped runs below use the coasting-window controller of the "
        "thruster presets instead of the thesis' full-state B arcs.",
        "",
        f"## Catalog thrusters at their preset masses ({days:g}-day capped runs)",
        "",
        markdown_table(["thruster", "mass [kg]", "F_max [N]", "Isp [s]", "floor [N]", "peak [N]",
                        "node err max [deg]", "incl err max [deg]", "propellant [kg]", "per year [kg/yr]",
                        "feasible below [kg]", "verdict", "broken limits"], rows),
        "",
        f"## Light: the thesis orbit as a noon-midnight and as a dawn-dusk orbit ({days:g}-day runs)",
        "",
        "NASA-457M on 80 kW Sun-tracking arrays (its 8.5-74 kW range): no thrust in the Moon's shadow, unless the "
        "battery runs it (the battery preset: 14 kWh, 10 kW to the thruster in shadow down to a 30 % reserve). "
        "'runs' is the fraction of the time the thruster can run at all, 'floor while running' the physical floor "
        "divided by it.",
        "",
        markdown_table(["preset", "β target [deg]", "β drift max [deg]", "time in shadow [-]", "eclipses",
                        "runs [-]", "thrust availability [-]", "mean available [N]", "floor while running [N]",
                        "lowest state of charge [-]", "propellant [kg]", "node err max [deg]", "verdict"], light_rows),
        "",
        "Per-year propellant is the run's rate extrapolated (feasibility.propellant_per_year_kg); the year-long "
        "campaign itself is `benchmarks/campaign_bench.py` (preset campaign-365-day-nasa-457m).",
    ]
    out = out_dir / "design.md"
    out.write_text("\n".join(md) + "\n")
    (out_dir / "design.json").write_text(json.dumps(data, indent=1, default=float))
    write_plotly_html(out_dir / "design.html", "Design with real thrusters", figs)
    return out
