// The feasibility panel of a control result (result.feasibility, control/feasibility.py): the
// verdict in big type, every broken limit with the time it first broke, the warnings, the
// physical floors, the run's ratios to them, the propellant budget and the largest mass the
// thruster can hold. Every number is shown with its unit and carries its raw value in
// data-value (the browser test compares them with the result's JSON).

import { el } from "./schema_form.js";
import { fmt } from "./units.js";
import { newtonsText as thrustText } from "./propulsion_editor.js";

const DAY = 86400;

/** "t = 0.0152 d (21.9 min)": days first (the run's unit), a finer unit for short times. */
export function timeText(t_s) {
  if (t_s === null || t_s === undefined || !Number.isFinite(t_s)) return "—";
  const d = `${fmt(t_s / DAY, 4)} d`;
  if (t_s === 0) return "0 d (at the start)";
  if (t_s < 3 * 3600) return `${d} (${fmt(t_s / 60, 3)} min)`;
  if (t_s < 2 * DAY) return `${d} (${fmt(t_s / 3600, 3)} h)`;
  return d;
}

const pct = (x) => (x === null || x === undefined ? "—" : `${fmt(100 * x, 3)} %`);
const ratio = (x) => (x === null || x === undefined ? "—" : `${fmt(x, 4)} ×`);
const num = (unit, digits = 4) => (x) => (x === null || x === undefined ? "—" : `${fmt(x, digits)} ${unit}`);
const newtons = (x) => (x === null || x === undefined ? "—" : thrustText(x));

/** One row of a group: [label, key (data-key), value, formatter, note]; null for a key the result lacks. */
function row(label, key, value, format, note = "") {
  if (value === undefined) return null;
  const dd = el("dd", { "data-key": key, text: format(value) });
  if (typeof value === "number") dd.dataset.value = String(value);
  else dd.dataset.value = "null";
  return el("div", { class: "feas-row" }, el("dt", { text: label, title: note || null }), dd, note ? el("span", { class: "feas-note", text: note }) : null);
}

function group(title, rows, cls = "") {
  if (!rows.some(Boolean)) return null;
  return el("section", { class: `feas-group ${cls}`.trim(), "aria-label": title }, el("h4", { text: title }), el("dl", {}, rows));
}

/** The panel for ``r`` (a control result with ``feasibility``), or null. */
export function feasibilityPanel(r) {
  const f = r.feasibility;
  if (!f || !f.verdict) return null;
  const formation = "r_rel_m" in r;
  const p = r.propulsion || {};
  const req = r.spec?.requirements || {};
  const verdict = f.verdict === "feasible" ? "feasible" : "infeasible";
  const span = r.summary?.duration_days ?? (f.flown_duration_s ?? (r.t_s?.length ? r.t_s[r.t_s.length - 1] - r.t_s[0] : 0)) / DAY;
  const available = f.thrust_available_N;
  const who = f.thruster === "custom" ? "a custom thruster" : f.thruster;
  const thrusterLine = available === null || available === undefined
    ? `${who}: no thrust limit (judged against the floors only)`
    : `${who}: ${thrustText(available)} available${p.count > 1 || (p.throttle ?? 1) < 1 ? ` (${p.count} × ${fmt(p.throttle, 3)} × one unit)` : ""}`
      + `${f.thrust_min_N ? `, minimum ${thrustText(f.thrust_min_N)}` : ""}${p.isp_s ? `, Isp ${fmt(p.isp_s, 5)} s` : ""}`
      + (formation ? `; ${f.thruster_layout || ""} layout, the law judged against it (formation laws are never capped)`
        : `${f.limit_thrust === false ? " — the controller was NOT capped (limit_thrust: false)" : ", every arc capped at it"}`);

  const reasons = (f.reasons || []).map((x) => el("li", { class: "feas-reason", "data-limit": x.limit, "data-t-s": x.t_s === null || x.t_s === undefined ? "null" : String(x.t_s) },
    el("strong", { text: x.limit }),
    el("span", { class: "feas-when", text: x.t_s === null || x.t_s === undefined ? "over the run" : `at t = ${timeText(x.t_s)}` }),
    el("span", { class: "feas-text", text: x.text })));
  const why = verdict === "feasible"
    ? el("p", { class: "feas-ok", text: `Every limit held over the ${fmt(span, 4)} d run: ${formation ? "peak thrust per axis, propellant" : "thrust, propellant, duty cycle, node and inclination errors"}.` })
    : el("div", {},
      el("p", { class: "feas-first", "data-value": String(f.first_violation_t_s ?? "null") },
        f.first_violation_t_s === null || f.first_violation_t_s === undefined
          ? document.createTextNode("Broken over the run as a whole:")
          : document.createTextNode(`First limit broken at t = ${timeText(f.first_violation_t_s)} — marked on the thrust and mass plots.`)),
      el("ul", { class: "feas-reasons" }, reasons));
  const warnings = (f.warnings || []).length
    ? el("ul", { class: "feas-warnings", "aria-label": "warnings" }, f.warnings.map((w) => el("li", { text: w })))
    : null;

  const reqNote = (key, unit) => (typeof req[key] === "number" ? `required ≤ ${fmt(req[key], 4)} ${unit}` : "");
  const groups = el("div", { class: "feas-grid" }, [
    group("Physical floor (any control)", [
      row("thrust floor", "thrust_floor_N", f.thrust_floor_N, newtons, `least constant thrust that holds the Sun-synchronous node rate at ${fmt(p.wet_mass_kg ?? r.summary?.mass_end_kg, 6)} kg`),
      r.power ? row("floor while it can run", "thrust_floor_when_runnable_N", f.thrust_floor_when_runnable_N, newtons, `the floor over the ${pct(f.runnable_fraction)} of the time the light (or the battery) lets the thruster run`) : null,
      row("Δv floor, this run", "dv_floor_ms", f.dv_floor_ms, num("m/s")),
      row("Δv floor per year", "dv_floor_per_year_ms", f.dv_floor_per_year_ms, num("m/s per year")),
      row("node rate needed", "node_rate_needed_deg_per_day", f.node_rate_needed_deg_per_day, num("deg/day"), "|Ω̇_ss − Ω̇_natural|"),
      row("natural node rate", "node_rate_natural_deg_per_day", f.node_rate_natural_deg_per_day,
        (x) => (typeof x === "number" && Math.abs(x) < 1e-9 ? "≈ 0 deg/day" : num("deg/day", 4)(x)), "J2 and the tides; zero for a polar orbit"),
    ]),
    group(formation ? "This run vs the thruster" : "This run vs the floor and the thruster", [
      row("Δv spent", "dv_ms", f.dv_ms, num("m/s")),
      row("Δv / floor", "dv_to_floor", f.dv_to_floor, ratio),
      row("peak thrust", "thrust_peak_N", f.thrust_peak_N, newtons, f.thrust_peak_t_s !== null && f.thrust_peak_t_s !== undefined ? `at t = ${timeText(f.thrust_peak_t_s)}` : ""),
      row("peak / floor", "thrust_peak_to_floor", f.thrust_peak_to_floor, ratio),
      row("peak / available", "thrust_peak_to_available", f.thrust_peak_to_available, ratio, available ? `available ${thrustText(available)}` : "no thruster limit"),
    ]),
    group("Propellant", [
      row("used", "propellant_used_kg", f.propellant_used_kg, num("kg")),
      row("tank", "propellant_tank_kg", f.propellant_tank_kg, num("kg"), f.propellant_tank_kg === null || f.propellant_tank_kg === undefined ? "no tank given (controller mass only)" : ""),
      row("per year at this rate", "propellant_per_year_kg", f.propellant_per_year_kg, num("kg/year")),
      row("life of the tank", "years_of_propellant", f.years_of_propellant, (x) => (x === null || x === undefined ? "—" : `${fmt(x, 3)} years`),
        typeof f.years_of_propellant === "number" ? `${fmt(f.years_of_propellant * 365.25, 4)} d at this run's rate` : "no tank given"),
    ]),
    group("Mass", [
      row("largest feasible mass", "mass_feasible_max_kg", f.mass_feasible_max_kg, num("kg", 5), "where the physical thrust floor equals the available thrust"),
      row("wet mass at start", "wet_mass_kg", p.wet_mass_kg ?? f.wet_mass_kg, num("kg", 6)),
      row("dry mass", "dry_mass_kg", p.dry_mass_kg ?? f.dry_mass_kg, num("kg", 6)),
      row("mass at the end", "mass_end_kg", r.summary?.mass_end_kg ?? (r.mass_kg?.length ? r.mass_kg[r.mass_kg.length - 1] : undefined), num("kg", 7)),
    ]),
    formation ? group(`Formation (${f.thruster_layout || "thrusters"})`, [
      ...Object.entries(f.thrust_peak_axis_N || {}).map(([a, v]) => row(`peak thrust, ${a} axis`, `thrust_peak_axis_N.${a}`, v, newtons,
        typeof f.thrust_peak_axis_t_s?.[a] === "number" ? `at t = ${timeText(f.thrust_peak_axis_t_s[a])}` : "")),
      row("formation life", "formation_life_years", f.formation_life_years, (x) => (x === null ? "— (no thrust needed)" : `${fmt(x, 4)} years`), "the tank's Δv over this run's Δv per year"),
      row("Δv rate", "dv_rate_ms_per_year", f.dv_rate_ms_per_year, num("m/s per year")),
      row("Δv in the tank", "dv_available_ms", f.dv_available_ms, num("m/s")),
      row("propellant / tank over the run", "propellant_to_tank_ratio", f.propellant_to_tank_ratio, ratio),
    ]) : null,
    group("Duty cycle and accuracy", [
      r.power ? row("thruster can run", "runnable_fraction", f.runnable_fraction, pct, `mean available thrust ${thrustText(f.thrust_available_mean_N)} (the arrays' power)`) : null,
      row("duty cycle", "duty_cycle", f.duty_cycle, pct, typeof req.duty_cycle_max === "number" ? `allowed ≤ ${pct(req.duty_cycle_max)}` : "fraction of the time the thruster fires"),
      row("below minimum thrust", "below_min_thrust_fraction", f.below_min_thrust_fraction, pct, f.thrust_min_N ? `time asking 0 < F < ${thrustText(f.thrust_min_N)}` : "no throttle floor given"),
      row("max node error", "node_error_max_deg", f.node_error_max_deg, num("deg"), reqNote("node_error_max_deg", "deg")),
      row("max inclination error", "inclination_error_max_deg", f.inclination_error_max_deg, num("deg"), reqNote("inclination_error_max_deg", "deg")),
    ]),
  ].filter(Boolean));
  return el("section", { class: `feasibility-card ${verdict}`, id: "feasibility", "aria-labelledby": "feasibility-title", "data-verdict": verdict },
    el("header", {}, el("h3", { id: "feasibility-title", text: "Feasibility" }),
      el("span", { class: "figure-note", text: f.floors_include ? `floors include ${f.floors_include}` : (f.method ? "peaks and floor time in closed form along the law (hover for the method)" : ""), title: f.method || null })),
    el("div", { class: "feas-top" },
      el("div", { class: "verdict-box" },
        el("div", { class: "verdict", id: "feasibility-verdict", role: "status", text: verdict.toUpperCase() }),
        el("div", { class: "verdict-thruster", text: thrusterLine })),
      el("div", { class: "verdict-why" }, why, warnings ? el("h4", { text: "Warnings" }) : null, warnings)),
    groups);
}
