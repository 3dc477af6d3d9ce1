// Result views drawn with plotly.js (served from the installed plotly package at /vendor/plotly.min.js).
// Each figure is chosen by the arrays a result carries (result shapes: the HTTP contract),
// so a propagate, control or formation result shows exactly what it has. Every axis has units.

import { el } from "./schema_form.js";
import { fmt, timeAxis } from "./units.js";
import { feasibilityPanel, timeText } from "./feasibility.js";
import { newtonsText as thrustText } from "./propulsion_editor.js";
import { powerFigures, shadowBandTraces, withEclipses } from "./lighting_plots.js";
import { runTimes, RUN_TIME_NOTE } from "./jobs.js";

/* global Plotly */

export const COLORS = ["#1f5fa8", "#d1495b", "#2e8b57", "#e08e0b", "#6a4c93", "#00798c", "#8d6e63", "#c2185b", "#546e7a", "#7cb342"];
export const MODE_COLORS = {
  "A-node": "rgba(31, 95, 168, 0.16)", "A-inclination": "rgba(46, 139, 87, 0.18)", "A-combined": "rgba(106, 76, 147, 0.17)",
  "B": "rgba(224, 142, 11, 0.20)", "inclination-only": "rgba(0, 121, 140, 0.17)",
};
const EXTRA_MODE_COLORS = ["rgba(141,110,99,0.2)", "rgba(194,24,91,0.15)", "rgba(84,110,122,0.2)"];
const G0 = 9.80665;
const MIN_SAMPLES_PER_REV = 24;  // fewer plotted samples per revolution: a formation's plane plots are drawn as dots

export const BASE_LAYOUT = {
  font: { family: "Inter, 'Segoe UI', Roboto, Arial, 'Liberation Sans', sans-serif", size: 11, color: "#1d2733" },
  paper_bgcolor: "#ffffff", plot_bgcolor: "#ffffff",
  separators: ".",  // no thousands separator: plotly would write "1,837.5" next to "1838" on one axis
  margin: { l: 70, r: 18, t: 30, b: 44 },
  hovermode: "x unified",
  legend: { orientation: "h", x: 0, y: 1, yanchor: "bottom", font: { size: 10 } },
};
const AXIS = { gridcolor: "#e3e8ee", zerolinecolor: "#c5ced8", linecolor: "#9aa7b4", showline: true, ticks: "outside", ticklen: 3 };
export const PLOT_CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ["lasso2d", "select2d"], toImageButtonOptions: { format: "svg" } };

export function modeColor(mode) {
  if (MODE_COLORS[mode]) return MODE_COLORS[mode];
  let h = 0; for (const c of String(mode)) h = (h * 31 + c.charCodeAt(0)) >>> 0;
  return EXTRA_MODE_COLORS[h % EXTRA_MODE_COLORS.length];
}

const axis = (title, extra = {}) => ({ ...AXIS, title: { text: title, standoff: 6 }, ...extra });

// Figures side by side need ≈ 300 px each for their tick labels and axis titles; in a narrower
// results panel (a 900 px window) a two-column grid is stacked into one column instead.
const NARROW_PX = 640;
let figureWidth = 0;
/** The width [px] figures are about to be drawn at (the results panel's); 0: unknown (wide). */
export function setFigureWidth(px) { figureWidth = px || 0; }
const isNarrow = () => figureWidth > 0 && figureWidth < NARROW_PX;

/** A one-row, two-column figure stacked into two rows when the panel is narrow. */
function stackIfNarrow(layout) {
  if (!isNarrow() || layout.grid?.rows !== 1 || layout.grid?.columns !== 2) return layout;
  return { ...layout, grid: { ...layout.grid, rows: 2, columns: 1, ygap: 0.3, roworder: "top to bottom" }, height: Math.round(layout.height * 1.8) };
}

/** Consecutive mode intervals merged: [{t0_s, t1_s, mode}]. */
export function mergedModes(modes) {
  const out = [];
  for (const m of modes || []) {
    const last = out[out.length - 1];
    if (last && last.mode === m.mode && Math.abs(last.t1_s - m.t0_s) < 1e-6 * Math.max(1, Math.abs(m.t0_s))) last.t1_s = m.t1_s;
    else out.push({ t0_s: m.t0_s, t1_s: m.t1_s, mode: m.mode });
  }
  return out;
}

/**
 * The controller-mode bands behind a history: one single-row heatmap whose bricks are the mode
 * intervals (exact edges). Drawn as an image, so thousands of switches cost no more than a few.
 */
function bandTraces(modes, tscale, xaxis, yaxis, lo, hi) {
  const names = [...new Set(modes.map((m) => m.mode))];
  const x = [], z = [], text = [];
  let last = null;
  for (const m of modes) {
    const a = m.t0_s * tscale, b = m.t1_s * tscale;
    if (last === null || Math.abs(a - last) > 1e-12 * Math.max(1, Math.abs(a))) {  // a gap: an empty brick
      if (last !== null) { z.push(null); text.push(""); }
      x.push(a);
    }
    x.push(b); z.push(names.indexOf(m.mode)); text.push(m.mode);
    last = b;
  }
  const k = names.length;
  const colorscale = names.flatMap((n, j) => [[j / k, modeColor(n)], [(j + 1) / k, modeColor(n)]]);
  return [{
    type: "heatmap", x, y: [lo, hi], z: [z], text: [text], zmin: -0.5, zmax: k - 0.5, colorscale, showscale: false,
    hoverinfo: "skip", xaxis, yaxis, name: "controller mode", showlegend: false, zsmooth: false,
  }];
}

function finiteRange(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) if (v !== null && Number.isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (!Number.isFinite(lo)) return [0, 1];
  const pad = hi > lo ? 0.06 * (hi - lo) : Math.max(Math.abs(lo) * 0.01, 1e-9);
  return [lo - pad, hi + pad];
}

/**
 * A grid of stacked/tiled time histories sharing one time axis.
 * panels: [{y: [...] or traces: [{y, name}], title: "a [km]"}]
 */
export function historyGrid(t, tAxis, panels, { columns = 1, modes = null, height } = {}) {
  if (isNarrow()) columns = 1;
  const rows = Math.ceil(panels.length / columns);
  const data = [], shadows = [];   // shadow bands go last in data: plotly draws heatmaps below the lines anyway
  const layout = {
    ...BASE_LAYOUT, grid: { rows, columns, pattern: "independent", roworder: "top to bottom", ygap: 0.3, xgap: 0.2 },
    height: height || Math.max(240, 170 * rows + 60), showlegend: panels.some((p) => p.traces?.length > 1 || p.traces?.some((tr) => tr.legend)),
  };
  if (layout.showlegend) layout.margin = { ...BASE_LAYOUT.margin, t: 40 };
  const x = t.map((v) => v * tAxis.scale);
  panels.forEach((panel, k) => {
    const n = k + 1;
    const xa = n === 1 ? "x" : `x${n}`, ya = n === 1 ? "y" : `y${n}`;
    const traces = panel.traces || [{ y: panel.y, name: panel.title }];
    const allY = traces.flatMap((tr) => tr.y);
    const range = panel.range || finiteRange(allY);
    if (modes?.length) data.push(...bandTraces(modes, tAxis.scale, xa, ya, range[0], range[1]));
    if (modes?.eclipses?.length) shadows.push(...shadowBandTraces(modes.eclipses, modes.tEnd, tAxis.scale, xa, ya, range[0], range[1]));
    traces.forEach((tr, j) => data.push({
      type: "scatter", mode: "lines", x, y: tr.y, name: tr.name, xaxis: xa, yaxis: ya,
      line: { width: 1.3, color: tr.color || COLORS[(panels.length > 1 && traces.length === 1 ? k : j) % COLORS.length], dash: tr.dash || "solid" },
      showlegend: layout.showlegend && (traces.length > 1 || Boolean(tr.legend)), legendgroup: tr.name, hovertemplate: `%{y:.6g}<extra>${tr.name}</extra>`,
    }));
    const onBottom = k >= panels.length - columns;
    layout[`xaxis${n === 1 ? "" : n}`] = axis(onBottom ? `t [${tAxis.unit}]` : "", n === 1 ? {} : { matches: "x" });
    layout[`yaxis${n === 1 ? "" : n}`] = axis(panel.title, { range, type: panel.log ? "log" : "linear", exponentformat: "power" });
  });
  data.push(...shadows);
  return { data, layout };
}

const column = (rows, k) => rows.map((r) => (r ? r[k] : null));
const norm3 = (v) => Math.hypot(v[0], v[1], v[2]);

/** Cumulative ∫|u| dt in m/s from an acceleration history in km/s² (trapezoid on the samples shown). */
export function cumulativeDv(t, accelKms2) {
  const out = [0];
  for (let k = 1; k < t.length; k++) {
    const a0 = norm3(accelKms2[k - 1]), a1 = norm3(accelKms2[k]);
    out.push(out[k - 1] + 0.5 * (a0 + a1) * (t[k] - t[k - 1]) * 1000);
  }
  return out;
}

/**
 * The Sun-synchronous reference node Ω_ss(t) [deg] the job measured its node error against:
 * Ω − (Ω − Ω_ss), with the job's ±180° wrap undone so the line is continuous.
 */
export function sunSyncReference(raanDeg, nodeErrorDeg) {
  const out = [];
  let prev = null;
  for (let k = 0; k < raanDeg.length; k++) {
    const a = raanDeg[k], d = nodeErrorDeg[k];
    if (a === null || d === null || a === undefined || d === undefined) { out.push(null); continue; }
    let ref = a - d;
    if (prev !== null) ref -= 360 * Math.round((ref - prev) / 360);
    out.push(ref);
    prev = ref;
  }
  return out;
}

/** First value found for ``key`` anywhere in a nested spec. */
export function findInSpec(spec, key) {
  if (!spec || typeof spec !== "object") return undefined;
  if (key in spec) return spec[key];
  for (const v of Object.values(spec)) {
    const found = findInSpec(v, key);
    if (found !== undefined) return found;
  }
  return undefined;
}

function unitOf(result, key, fallback) {
  return result.units?.[key] || fallback;
}

// --- figure catalogue -------------------------------------------------------------------------

/** The figures a result supports, in display order: [{id, title, note, build() -> {data, layout}}]. */
export function figuresFor(result) {
  return "r_rel_m" in result ? formationFigures(result) : lunarFigures(result);
}

function lunarFigures(r) {
  const t = r.t_s || [];
  const tAxis = timeAxis(t.length ? t[t.length - 1] - t[0] : 0);  // days for long runs, minutes for a 0.03-day arc
  const modes = withEclipses(mergedModes(r.modes), r);
  const figs = [];
  const el_ = r.elements || {};
  if (el_.a_km) {
    figs.push({
      id: "elements", nav: "Elements", title: "Osculating elements (inertial frame)", note: [modes.length ? "bands: controller mode" : "", modes.eclipses.length ? "grey: shadow" : ""].filter(Boolean).join("; "),
      build: () => historyGrid(t, tAxis, [
        { y: el_.a_km, title: "a [km]" }, { y: el_.e, title: "e [–]" },
        { y: el_.i_deg, title: "i [deg]" }, { y: el_.raan_deg, title: "Ω [deg]" },
        { y: el_.argp_deg, title: "ω [deg]" }, { y: el_.nu_deg, title: "ν [deg]" },
      ], { columns: 2, modes }),
    });
  }
  const geo = [];
  if (r.periapsis_alt_km) geo.push({ y: r.periapsis_alt_km, title: "periapsis altitude [km]" });
  if (r.raan_rotating_deg) geo.push({ y: r.raan_rotating_deg, title: "Ω_R rotating node [deg]" });
  if (geo.length) figs.push({ id: "periapsis", nav: "Periapsis & node", title: "Periapsis altitude and rotating-frame node", build: () => historyGrid(t, tAxis, geo, { modes }) });
  const sso = [];
  const reference = r.node_error_deg && el_.raan_deg ? sunSyncReference(el_.raan_deg, r.node_error_deg) : null;
  if (reference) {
    sso.push({ title: "Ω [deg]", traces: [{ y: el_.raan_deg, name: "Ω node (inertial)", color: COLORS[0] },
      { y: reference, name: "Ω_ss Sun-synchronous reference", color: "#333", dash: "dash" }] });
  }
  if (r.node_error_deg) sso.push({ traces: [{ y: r.node_error_deg, name: "node error Ω − Ω_ss", color: COLORS[1] }], title: "node error [deg]" });
  if (r.inclination_error_deg) sso.push({ traces: [{ y: r.inclination_error_deg, name: `inclination error i − ${fmt(findInSpec(r.spec, "target_inclination_deg") ?? 90, 6)}°`, color: COLORS[2] }], title: "inclination error [deg]" });
  if (sso.length) {
    figs.push({ id: "sso", nav: "SSO errors", title: "Node and inclination against the Sun-synchronous polar reference",
      note: r.conventions?.node_reference || "", build: () => historyGrid(t, tAxis, sso, { modes }) });
  }
  const L = r.lighting;
  if (L?.beta_deg?.length === t.length) {
    const panels = [{ title: "β [deg]", traces: [{ y: L.beta_deg, name: "β: Sun above the orbit plane", color: COLORS[0], legend: true },
      ...(typeof L.beta_target_deg === "number" ? [{ y: t.map(() => L.beta_target_deg), name: `Sun-synchronous target β ${fmt(L.beta_target_deg, 4)}° (held constant)`, color: "#333", dash: "dash", legend: true }] : [])] }];
    const shadowPanel = panels.length;   // eclipses as exact steps (entry/exit refined between samples), not sample ramps
    panels.push({ title: "eclipse [0/1]", range: [-0.05, 1.05], traces: [] });
    if (L.ltan_h?.length === t.length) panels.push({ title: "LTAN [h]", traces: [{ y: L.ltan_h, name: "local solar time of the ascending node", color: COLORS[2], legend: true }] });
    const ecl = L.eclipses || [];
    const longest = ecl.reduce((m, e) => Math.max(m, e.duration_s || 0), 0);
    figs.push({
      id: "lighting", nav: "Light", title: "Lighting: β angle, shadows and the node's local time",
      note: `${ecl.length} eclipse${ecl.length === 1 ? "" : "s"} (Moon${ecl.some((e) => e.body === "earth") ? " and Earth" : ""}), ${fmt(100 * (L.shadow_time_fraction || 0), 3)} % of the time in shadow` + (ecl.length ? `, longest ${fmt(longest / 60, 4)} min` : ""),
      build: () => {
        const fig = historyGrid(t, tAxis, panels, { modes });
        const x = [t[0]], y = [0];
        for (const e of ecl) {
          const x1 = e.exit_s ?? t[t.length - 1];
          x.push(e.entry_s, e.entry_s, x1, x1);
          y.push(0, 1, 1, 0);
        }
        x.push(t[t.length - 1]); y.push(0);
        const n = shadowPanel + 1;
        fig.data.push({ type: "scatter", mode: "lines", x: x.map((v) => v * tAxis.scale), y, name: `eclipse (${L.model} shadow ≥ ½; Moon or Earth)`,
          line: { color: "#555", width: 1.5 }, xaxis: `x${n}`, yaxis: `y${n}`, showlegend: true, hovertemplate: "%{y}<extra>eclipse</extra>" });
        fig.layout.showlegend = true;
        fig.layout.margin = { ...fig.layout.margin, t: 46 };
        return fig;
      },
    });
  }
  if (r.thrust_dense?.t_s?.length) {
    figs.push({
      id: "thrust", nav: "Thrust history & cap", title: "Thrust magnitude inside every arc, against the thruster",
      note: "dense: samples inside every arc, whatever the output step; lines: cap, physical floor" + (r.feasibility?.first_violation_t_s != null ? "; red vertical line: first limit broken" : ""),
      build: () => denseThrustFigure(r, tAxis, modes),
    });
  }
  figs.push(...powerFigures(r, tAxis, modes, historyGrid, fmt));
  if (r.mass_kg?.length) {
    figs.push({ id: "mass", nav: "Mass & propellant", title: "Mass and propellant", note: "the mass burns with the thrust: ṁ = −|F| / (Isp·g₀)", build: () => massFigure(r, tAxis, modes) });
  }
  if (r.u_rtn_kms2 || r.thrust_N) {
    const massHistory = r.mass_kg?.length === t.length ? r.mass_kg : null;
    const mass = massHistory ? null : findInSpec(r.spec, "spacecraft_mass_kg");
    const step = findInSpec(r.spec, "output_step_s");
    figs.push({
      id: "control", nav: "Thrust", title: "Thrust: RTN components and magnitude" + (r.thrust_dense ? " at the output samples" : ""),
      note: [massHistory ? "F = m(t)·u with the burning mass m(t)" : (r.u_rtn_kms2 && mass ? `F = m·u with m = ${fmt(mass, 6)} kg (controller.spacecraft_mass_kg)` : ""),
        r.thrust_dense && step ? `sampled every ${fmt(step, 4)} s: arcs shorter than that are missed here (the dense history above resolves them)` : ""].filter(Boolean).join("; "),
      build: () => {
        const panels = [];
        if (r.u_rtn_kms2 && (mass || massHistory)) {
          const newtons = (k) => r.u_rtn_kms2.map((u, i) => (u ? u[k] * 1000 * (massHistory ? massHistory[i] : mass) : null));
          panels.push({ title: "F [N]", traces: [{ y: newtons(0), name: "F_R radial" }, { y: newtons(1), name: "F_T transverse" }, { y: newtons(2), name: "F_N normal" }] });
        } else if (r.u_rtn_kms2) {
          const mm = (k) => r.u_rtn_kms2.map((u) => (u ? u[k] * 1e6 : null));
          panels.push({ title: "u [mm/s²]", traces: [{ y: mm(0), name: "u_R radial" }, { y: mm(1), name: "u_T transverse" }, { y: mm(2), name: "u_N normal" }] });
        }
        if (r.thrust_N) {
          const traces = [{ y: r.thrust_N, name: "|F| thrust magnitude", color: "#444" }];
          const cap = r.thrust_dense ? null : findInSpec(r.spec, "thrust_max_N");  // a dense result draws its cap in the figure above
          if (typeof cap === "number") traces.push({ y: t.map(() => cap), name: `thrust cap ${fmt(cap, 4)} N`, color: COLORS[1], dash: "dot" });
          panels.push({ title: "|F| [N]", traces });
        }
        return historyGrid(t, tAxis, panels, { modes });
      },
    });
  }
  if (r.costates) {
    const { names, units } = costateLabels(r);
    figs.push({
      id: "costates", nav: "Costates", title: "Costates λ (rotating-frame components)",
      note: "left: λ_r (position), right: λ_v (velocity)",
      build: () => historyGrid(t, tAxis, [0, 3, 1, 4, 2, 5].map((k) => ({ y: column(r.costates, k), title: `${names[k]} [${units[k]}]` })), { columns: 2, modes }),
    });
  }
  const accel = r.u_rotating_kms2 || r.u_rtn_kms2;
  if (accel) {
    figs.push({
      id: "dv", nav: "Δv & propellant", title: "Δv and propellant",
      note: r.dv_cumulative_ms ? "cumulative Δv integrated with the trajectory; dashed: the job's reported totals" : "cumulative curves integrated from the plotted samples; dashed: the job's reported totals",
      build: () => {
        const dv = r.dv_cumulative_ms || cumulativeDv(t, accel);
        // the rocket equation from the start mass and the Isp the job flew with (its propulsion block, or the controller's)
        const mass = r.propulsion?.wet_mass_kg ?? findInSpec(r.spec, "spacecraft_mass_kg"), isp = r.propulsion?.isp_s ?? findInSpec(r.spec, "isp_s");
        const reportedDv = typeof r.dv_ms === "number" ? r.dv_ms : null;
        const reportedProp = typeof r.propellant_kg === "number" ? r.propellant_kg : null;
        const panels = [{ title: "Δv [m/s]", range: finiteRange([...dv, reportedDv]), traces: [{ y: dv, name: "Δv cumulative" }] }];
        if (mass && isp) {
          const prop = dv.map((d) => (d === null ? null : mass * (1 - Math.exp(-d / (isp * G0)))));
          panels.push({ title: "propellant [kg]", range: finiteRange([...prop, reportedProp]), traces: [{ y: prop, name: "propellant used (rocket equation)", color: COLORS[3] }] });
        }
        const fig = historyGrid(t, tAxis, panels, { modes });
        const x = [t[0] * tAxis.scale, t[t.length - 1] * tAxis.scale];
        if (reportedDv !== null) fig.data.push({ type: "scatter", mode: "lines", x, y: [reportedDv, reportedDv], name: `reported Δv ${fmt(reportedDv, 5)} m/s`, line: { dash: "dash", color: "#333", width: 1 }, xaxis: "x", yaxis: "y" });
        if (reportedProp !== null && panels.length > 1) fig.data.push({ type: "scatter", mode: "lines", x, y: [reportedProp, reportedProp], name: `reported propellant ${fmt(reportedProp, 5)} kg`, line: { dash: "dash", color: "#333", width: 1 }, xaxis: "x2", yaxis: "y2" });
        fig.layout.showlegend = true;
        fig.layout.margin = { ...fig.layout.margin, t: 46 };
        return fig;
      },
    });
  }
  if (modes.length) figs.push({ id: "modes", nav: "Mode timeline", title: "Controller mode timeline", build: () => modeTimeline(modes, tAxis) });
  if (r.arcs?.length) figs.push({ id: "arcs", nav: "Convergence", title: "Per-arc convergence of the shooting solver", build: () => arcFigure(r.arcs, tAxis) });
  return figs;
}

/** The thrust cap drawn on the thrust plot: the job's cap, or the thruster's maximum when uncapped. */
export function thrustLimit(r) {
  if (typeof r.thrust_cap_N === "number") return { value: r.thrust_cap_N, capped: true };
  const available = r.feasibility?.thrust_available_N;
  if (typeof available === "number") return { value: available, capped: false };
  return null;
}

/** The first broken limit: {t_s, limit} (null when the verdict is feasible or no time is known). */
export function firstViolation(r) {
  const f = r.feasibility;
  if (!f || f.first_violation_t_s === null || f.first_violation_t_s === undefined) return null;
  const first = (f.reasons || []).filter((x) => x.t_s !== null && x.t_s !== undefined).sort((a, b) => a.t_s - b.t_s)[0];
  return { t_s: f.first_violation_t_s, limit: first?.limit || "limit" };
}

const hline = (x0, x1, y, name, color, dash, xaxis = "x", yaxis = "y") => ({
  type: "scatter", mode: "lines", x: [x0, x1], y: [y, y], name, xaxis, yaxis, line: { color, dash, width: 1.6 }, hoverinfo: "name", showlegend: true,
});

/** A vertical line at the first broken limit (a trace, so it is in the legend and the data). */
function violationMarks(v, tAxis, ranges, axes) {
  const x = v.t_s * tAxis.scale;
  const data = axes.map(([xa, ya], k) => ({
    type: "scatter", mode: "lines+markers", x: [x, x], y: ranges[k], name: `first violation: ${v.limit} at t = ${timeText(v.t_s)}`,
    xaxis: xa, yaxis: ya, line: { color: "#b3261e", width: 2 }, marker: { symbol: "triangle-down", size: [0, 9], color: "#b3261e" },
    legendgroup: "violation", showlegend: k === 0, hoverinfo: "name",
  }));
  return { data, x };
}

function denseThrustFigure(r, tAxis, modes) {
  const d = r.thrust_dense;
  const f = r.feasibility || {};
  const limit = thrustLimit(r);
  const floor = typeof f.thrust_floor_N === "number" ? f.thrust_floor_N : null;
  const tmin = typeof f.thrust_min_N === "number" ? f.thrust_min_N : null;
  const peak = typeof r.thrust_max_N === "number" ? r.thrust_max_N : null;
  const range = finiteRange([...d.thrust_N, 0, limit?.value, floor, peak]);
  range[0] = Math.min(range[0], 0);
  // When the law asks far more than the thruster gives (uncapped), a linear axis flattens the cap and
  // the floor onto zero: the axis starts logarithmic (a button switches to linear).
  const lines = [limit?.value, floor, tmin].filter((v) => typeof v === "number" && v > 0);
  const top = Math.max(peak ?? 0, ...d.thrust_N.filter(Number.isFinite));
  const useLog = lines.length > 0 && top > 30 * Math.min(...lines);
  let logRange = null, bandRange = range;
  if (useLog) {
    const lo = Math.min(...lines) / 3, hi = top * 1.6;
    logRange = [Math.log10(lo), Math.log10(hi)];
    bandRange = [lo, hi];
  }
  const fig = historyGrid(d.t_s, tAxis, [{ title: "|F| [N]", range: bandRange, traces: [{ y: d.thrust_N, name: "|F| thrust (dense, every arc)", color: "#1d2733", legend: true }] }], { modes });
  if (useLog) {
    fig.layout.yaxis = { ...fig.layout.yaxis, type: "log", range: logRange, dtick: 1, title: { text: "|F| [N] (log)", standoff: 6 } };
    fig.axisChoices = {  // drawn as buttons in the figure's header (renderResult)
      label: "thrust axis", active: "log",
      options: {
        log: { "yaxis.type": "log", "yaxis.range": logRange, "yaxis.dtick": 1, "yaxis.title.text": "|F| [N] (log)" },
        linear: { "yaxis.type": "linear", "yaxis.range": range, "yaxis.dtick": null, "yaxis.title.text": "|F| [N]" },
      },
    };
  }
  const t = r.t_s || d.t_s;
  const x0 = Math.min(t[0], d.t_s[0]) * tAxis.scale, x1 = Math.max(t[t.length - 1], d.t_s[d.t_s.length - 1]) * tAxis.scale;
  if (limit) {
    const who = f.thruster && f.thruster !== "custom" ? f.thruster : "thruster";
    fig.data.push(hline(x0, x1, limit.value, limit.capped ? `thrust cap ${thrustText(limit.value)} (${who}; every arc held under it)` : `${who} maximum ${thrustText(limit.value)} (not a cap: limit_thrust off)`, "#d1495b", "dash"));
  }
  const avail = d.thrust_available_N;
  if (r.propulsion?.power && avail?.length === d.t_s.length) {   // solar-electric: what the light allows, arc by arc
    fig.data.push({ type: "scatter", mode: "lines", x: d.t_s.map((v) => v * tAxis.scale), y: avail, name: "available thrust (arrays' power, shadow)",
      line: { color: "#d1495b", width: 1, shape: "hv" }, xaxis: "x", yaxis: "y", hovertemplate: "%{y:.4g} N<extra>available</extra>" });
  }
  if (floor !== null) fig.data.push(hline(x0, x1, floor, `physical floor ${thrustText(floor)} (least constant thrust)`, "#2e8b57", "dot"));
  if (tmin !== null) fig.data.push(hline(x0, x1, tmin, `thruster minimum ${thrustText(tmin)}`, "#8d99a6", "dashdot"));
  if (peak !== null && typeof r.thrust_max_t_s === "number") {
    fig.data.push({ type: "scatter", mode: "markers", x: [r.thrust_max_t_s * tAxis.scale], y: [peak], name: `peak ${thrustText(peak)} at t = ${timeText(r.thrust_max_t_s)}`,
      marker: { symbol: "diamond", size: 9, color: "#e08e0b", line: { color: "#1d2733", width: 1 } }, xaxis: "x", yaxis: "y", hoverinfo: "name" });
  }
  const v = firstViolation(r);
  if (v) {
    const marks = violationMarks(v, tAxis, [bandRange], [["x", "y"]]);
    fig.data.push(...marks.data);
  }
  fig.layout.showlegend = true;
  fig.layout.height = 330;
  fig.layout.margin = { ...BASE_LAYOUT.margin, t: 64 };
  return fig;
}

/** A formation's thrust (per axis, or the magnitude when gimballed) with the thruster's limits. */
function formationThrustFigure(r, t, tAxis, segments) {
  const f = r.feasibility;
  const perAxis = f.thruster_layout === "per-axis";
  const traces = perAxis
    ? ["x", "y", "z"].map((a, k) => ({ y: r.thrust_N.map((v) => (v ? Math.abs(v[k]) : null)), name: `|F_${a}| ${["radial", "along-track", "cross-track"][k]}`, color: COLORS[k], legend: true }))
    : [{ y: r.thrust_mag_N, name: "|F| thrust", color: "#1d2733", legend: true }];
  const range = finiteRange([...traces.flatMap((tr) => tr.y), 0, f.thrust_available_N]);
  range[0] = Math.min(range[0], 0);
  const fig = historyGrid(t, tAxis, [{ title: perAxis ? "|F_i| per axis [N]" : "|F| [N]", range, traces }], { modes: segments });
  const x0 = t[0] * tAxis.scale, x1 = t[t.length - 1] * tAxis.scale;
  if (typeof f.thrust_available_N === "number") fig.data.push(hline(x0, x1, f.thrust_available_N, `${f.thruster} maximum ${thrustText(f.thrust_available_N)}${perAxis ? " per axis" : ""}`, "#d1495b", "dash"));
  if (typeof f.thrust_min_N === "number") fig.data.push(hline(x0, x1, f.thrust_min_N, `thruster minimum ${thrustText(f.thrust_min_N)}`, "#8d99a6", "dashdot"));
  const v = firstViolation(r);
  if (v) {
    const marks = violationMarks(v, tAxis, [range], [["x", "y"]]);
    fig.data.push(...marks.data);
  }
  fig.layout.showlegend = true;
  fig.layout.margin = { ...BASE_LAYOUT.margin, t: 64 };
  return fig;
}

function massFigure(r, tAxis, modes) {
  const t = r.t_s;
  const p = r.propulsion || {};
  const f = r.feasibility || {};
  const tank = typeof f.propellant_tank_kg === "number" ? f.propellant_tank_kg : null;
  const dry = tank !== null && typeof p.dry_mass_kg === "number" ? p.dry_mass_kg : null;
  const massRange = finiteRange([...r.mass_kg, dry]);
  const panels = [{ title: "mass [kg]", range: massRange, traces: [{ y: r.mass_kg, name: "mass m(t)", color: COLORS[0], legend: true }] }];
  let propRange = null, tankShown = false;
  const used = r.propellant_used_kg?.length === t.length ? r.propellant_used_kg : null;
  if (used) {
    const usedMax = Math.max(0, ...used.filter(Number.isFinite));
    tankShown = tank !== null && usedMax >= 0.05 * tank;  // else the tank line would flatten the curve onto zero
    propRange = finiteRange([...used, 0, tankShown ? tank : null]);
    panels.push({ title: "propellant used [kg]", range: propRange, traces: [{ y: used, name: "propellant used", color: COLORS[3], legend: true }] });
  }
  const fig = historyGrid(t, tAxis, panels, { modes });
  const x0 = t[0] * tAxis.scale, x1 = t[t.length - 1] * tAxis.scale;
  if (dry !== null) fig.data.push(hline(x0, x1, dry, `dry mass ${fmt(dry, 6)} kg (tank empty)`, "#b3261e", "dash"));
  if (tankShown) fig.data.push(hline(x0, x1, tank, `tank ${fmt(tank, 5)} kg`, "#b3261e", "dash", "x2", "y2"));
  else if (tank !== null && used) {
    const last = used[used.length - 1];
    fig.layout.annotations = [...(fig.layout.annotations || []), {
      xref: "x2 domain", yref: "y2 domain", x: 0.01, y: 0.97, xanchor: "left", yanchor: "top", showarrow: false, bgcolor: "rgba(255,255,255,0.85)",
      font: { size: 10.5, color: "#b3261e" }, text: `tank ${fmt(tank, 5)} kg (off the axis): ${fmt(last, 4)} kg used, ${fmt(100 * last / tank, 3)} % of it`,
    }];
  }
  const v = firstViolation(r);
  if (v) {
    const axes = propRange ? [["x", "y"], ["x2", "y2"]] : [["x", "y"]];
    const marks = violationMarks(v, tAxis, propRange ? [massRange, propRange] : [massRange], axes);
    fig.data.push(...marks.data);
  }
  fig.layout.showlegend = true;
  fig.layout.margin = { ...BASE_LAYOUT.margin, t: 46 };
  return fig;
}

/** Names and units of the six costate columns: λ_r and λ_v components when the result says so. */
export function costateLabels(r) {
  const text = String(r.units?.costates || "");
  const m = text.match(/λ_r \[([^\]]+)\].*λ_v \[([^\]]+)\]/);
  if (m) return { names: ["λ_r,x", "λ_r,y", "λ_r,z", "λ_v,x", "λ_v,y", "λ_v,z"], units: [m[1], m[1], m[1], m[2], m[2], m[2]] };
  return { names: ["λ₁", "λ₂", "λ₃", "λ₄", "λ₅", "λ₆"], units: Array(6).fill(text || "–") };
}

function modeTimeline(modes, tAxis) {
  const names = [...new Set(modes.map((m) => m.mode))];
  const data = names.map((name) => {
    const ms = modes.filter((m) => m.mode === name);
    return {
      type: "bar", orientation: "h", name, y: ms.map(() => name), base: ms.map((m) => m.t0_s * tAxis.scale),
      x: ms.map((m) => (m.t1_s - m.t0_s) * tAxis.scale), marker: { color: modeColor(name).replace(/[\d.]+\)$/, "0.85)") },
      hovertemplate: `${name}: %{base:.4f} – %{customdata:.4f} ${tAxis.unit}<extra></extra>`, customdata: ms.map((m) => m.t1_s * tAxis.scale),
    };
  });
  return { data, layout: { ...BASE_LAYOUT, hovermode: "closest", barmode: "overlay", height: 60 + 34 * names.length, showlegend: false,
    xaxis: axis(`t [${tAxis.unit}]`), yaxis: axis("mode", { type: "category", automargin: true }) } };
}

/**
 * Per-arc convergence of the boundary-value solver. Residuals are scaled by their tolerances
 * (control/shooting.py), so an arc has converged when its residual is at or below 1 (dotted line).
 */
function arcFigure(arcs, tAxis) {
  const data = [];
  const step = Math.ceil(arcs.length / 24);
  const shown = arcs.map((a, k) => [a, k]).filter(([, k]) => k % step === 0 || !arcs[k].converged).slice(0, 40);
  let maxIter = 1;
  shown.forEach(([a, k], j) => {
    const h = a.residual_history || [];
    maxIter = Math.max(maxIter, h.length - 1);
    data.push({ type: "scatter", mode: "lines+markers", x: h.map((_, i) => i), y: h, name: `arc ${k + 1} (${a.mode})`,
      line: { width: 1, color: a.converged ? COLORS[j % COLORS.length] : "#d1495b", dash: a.converged ? "solid" : "dot" }, marker: { size: 4 },
      xaxis: "x", yaxis: "y", showlegend: false,
      hovertemplate: `arc ${k + 1} ${a.mode}${a.converged ? "" : " (not converged)"}<br>iteration %{x}: residual %{y:.3e}<extra></extra>` });
  });
  data.push({ type: "scatter", mode: "lines", x: [0, maxIter], y: [1, 1], name: "tolerance (scaled residual = 1)", xaxis: "x", yaxis: "y",
    line: { color: "#333", dash: "dot", width: 1 }, showlegend: false, hoverinfo: "skip" });
  const mid = arcs.map((a) => 0.5 * (a.t0_s + a.t1_s) * tAxis.scale);
  data.push({ type: "bar", x: mid, y: arcs.map((a) => a.iterations), width: arcs.map((a) => Math.max((a.t1_s - a.t0_s) * tAxis.scale * 0.9, 0)),
    marker: { color: arcs.map((a) => (a.converged ? "#2e8b57" : "#d1495b")) }, name: "iterations", xaxis: "x2", yaxis: "y2", showlegend: false,
    customdata: arcs.map((a, k) => [k + 1, a.mode, a.converged ? "converged" : "NOT converged", a.wall_s ?? null]),
    hovertemplate: "arc %{customdata[0]} (%{customdata[1]}) at %{x:.4g} " + tAxis.unit + ": %{y} iterations, %{customdata[2]}, %{customdata[3]:.3g} s<extra></extra>" });
  const t0 = Math.min(...arcs.map((a) => a.t0_s)) * tAxis.scale, t1 = Math.max(...arcs.map((a) => a.t1_s)) * tAxis.scale;
  const failed = arcs.filter((a) => !a.converged).length;
  return { data, layout: stackIfNarrow({ ...BASE_LAYOUT, hovermode: "closest", height: 300, grid: { rows: 1, columns: 2, pattern: "independent", xgap: 0.14 },
    annotations: [{ xref: "paper", yref: "paper", x: 1, y: 1.02, xanchor: "right", yanchor: "bottom", showarrow: false, font: { size: 10.5, color: "#5b6878" },
      text: `${arcs.length - failed} of ${arcs.length} arcs converged (green); ${failed} not (red)` }],
    xaxis: axis("iteration [–]", { dtick: maxIter <= 10 ? 1 : undefined }), yaxis: axis("scaled residual ‖F‖/tol [–]", { type: "log", exponentformat: "power" }),
    xaxis2: axis(`t [${tAxis.unit}] (one bar per arc)`, { range: [t0, t1 > t0 ? t1 : t0 + 1] }),
    yaxis2: axis("iterations [–]", { rangemode: "tozero", dtick: Math.max(...arcs.map((a) => a.iterations)) <= 8 ? 1 : undefined }) }) };
}

function formationFigures(r) {
  const t = r.t_s || [];
  const tAxis = timeAxis(t.length ? t[t.length - 1] - t[0] : 0);
  const x = column(r.r_rel_m, 0), y = column(r.r_rel_m, 1), z = column(r.r_rel_m, 2);
  // A long run plotted with few samples per revolution: lines would be chords cutting across the
  // orbit (a filled block, a polygon); dots each lie on the trajectory.
  const period = r.orbit?.period_s;
  const span = t.length ? t[t.length - 1] - t[0] : 0;
  const perRev = period > 0 && span > 0 ? t.length / (span / period) : Infinity;
  const dots = perRev < MIN_SAMPLES_PER_REV;
  const planeTrace = (color) => (dots ? { mode: "markers", marker: { size: 2.5, color } } : { mode: "lines", line: { color, width: 1.5 } });
  const figs = [{
    id: "relative", nav: "Relative x–y, y–z", title: "Relative trajectory in the CW frame (x radial, y along-track, z cross-track)",
    note: dots ? `dots: ${fmt(perRev, 2)} samples per revolution plotted (too few for lines, which would cut across the orbit); every extreme sample kept` : "",
    build: () => ({
      data: [
        { type: "scatter", ...planeTrace(COLORS[0]), x: y, y: x, name: "x–y plane", xaxis: "x", yaxis: "y", hovertemplate: "y %{x:.4g} m, x %{y:.4g} m<extra></extra>" },
        { type: "scatter", mode: "markers", x: [0], y: [0], name: "target", marker: { symbol: "square", size: 8, color: "#333" }, xaxis: "x", yaxis: "y" },
        { type: "scatter", ...planeTrace(COLORS[1]), x: y, y: z, name: "y–z plane", xaxis: "x2", yaxis: "y2", hovertemplate: "y %{x:.4g} m, z %{y:.4g} m<extra></extra>" },
        { type: "scatter", mode: "markers", x: [0], y: [0], name: "target", marker: { symbol: "square", size: 8, color: "#333" }, xaxis: "x2", yaxis: "y2", showlegend: false },
      ],
      layout: stackIfNarrow({ ...BASE_LAYOUT, hovermode: "closest", height: 360, grid: { rows: 1, columns: 2, pattern: "independent", xgap: 0.14 },
        xaxis: axis("y along-track [m]"), yaxis: axis("x radial [m]", { scaleanchor: "x", scaleratio: 1 }),
        xaxis2: axis("y along-track [m]"), yaxis2: axis("z cross-track [m]", { scaleanchor: "x2", scaleratio: 1 }) }),
    }),
  }, {
    id: "relative3d", nav: "Relative 3-D", title: "Relative trajectory, 3-D [m]",
    build: () => ({
      data: [
        // coloured by time with a colour bar; not in the legend (plotly cannot draw a per-point colour there: "Invalid color specifier")
        { type: "scatter3d", mode: "lines", x, y, z, name: "chaser", showlegend: false, hovertemplate: `x %{x:.4g} m, y %{y:.4g} m, z %{z:.4g} m<extra>chaser</extra>`,
          line: { color: t.map((v) => v * tAxis.scale), colorscale: "Viridis", width: 4, showscale: true, colorbar: { title: { text: `t [${tAxis.unit}]` }, thickness: 10, len: 0.8 } } },
        { type: "scatter3d", mode: "markers", x: [0], y: [0], z: [0], name: "target", marker: { size: 4, color: "#333", symbol: "square" } },
      ],
      layout: { ...BASE_LAYOUT, height: 420, hovermode: "closest", margin: { l: 0, r: 0, t: 10, b: 0 },
        scene: { aspectmode: "data", xaxis: { title: { text: "x radial [m]" } }, yaxis: { title: { text: "y along-track [m]" } }, zaxis: { title: { text: "z cross-track [m]" } } } },
    }),
  }];
  const segments = (r.segments || []).length > 1 ? r.segments.map((g) => ({ t0_s: g.t0_s, t1_s: g.t1_s, mode: g.label })) : null;
  if (r.a_cmd_ms2) {
    figs.push({
      id: "thrust", nav: "Acceleration", title: "Commanded acceleration", note: segments ? "bands: phases of the manoeuvre" : "",
      build: () => historyGrid(t, tAxis, [
        { title: "a [m/s²]", traces: [{ y: column(r.a_cmd_ms2, 0), name: "a_x radial" }, { y: column(r.a_cmd_ms2, 1), name: "a_y along-track" }, { y: column(r.a_cmd_ms2, 2), name: "a_z cross-track" }] },
        ...(r.a_mag_ms2 ? [{ title: "|a| [m/s²]", traces: [{ y: r.a_mag_ms2, name: "|a|", color: "#444" }] }] : []),
      ], { modes: segments }),
    });
  }
  if (r.feasibility?.verdict && r.thrust_N?.length === t.length) {
    figs.push({ id: "thruster", nav: "Thrust vs thruster", title: "Thrust against the thruster", note: "the law's thrust F = m(t)·a; lines: the thruster's maximum and minimum",
      build: () => formationThrustFigure(r, t, tAxis, segments) });
  }
  if (r.feasibility?.verdict && r.mass_kg?.length === t.length) {
    figs.push({ id: "mass", nav: "Mass & propellant", title: "Mass and propellant", note: "the mass burns with the thrust: ṁ = −|F| / (Isp·g₀)", build: () => massFigure(r, tAxis, segments) });
  }
  if (r.plots?.tracking_error_deg?.length === t.length) {
    figs.push({ id: "tracking", nav: "Sun tracking", title: "Sun-vector tracking error", build: () => historyGrid(t, tAxis, [{ y: r.plots.tracking_error_deg, title: "tracking error [deg]" }]) });
  }
  const vs = r.verification_series || {};
  const checks = [["cw_position_error_m", "numerical CW vs the law's closed form"], ["nonlinear_position_error_m", "two-body nonlinear vs CW"]].filter(([k]) => vs[k]?.length === t.length);
  if (checks.length) {
    figs.push({
      id: "verification", nav: "Verification", title: "Verification: position differences along the trajectory",
      note: "log scale; zero differences are not drawn",
      build: () => historyGrid(t, tAxis, [{ title: "|Δr| [m]", log: true, range: logRange(checks.flatMap(([k]) => vs[k])),
        traces: checks.map(([k, name], j) => ({ y: vs[k].map((v) => (v > 0 ? v : null)), name, color: COLORS[j + 1] })) }]),
    });
  }
  const surfaces = r.plots?.reachable_surface;
  if (surfaces?.surfaces?.length) {
    figs.push({
      id: "reachable", nav: `Fig ${surfaces.figure}`, title: `Fig ${surfaces.figure}: ${surfaces.title}`, note: `${surfaces.source}; ${surfaces.assumptions}`,
      build: () => ({
        data: surfaces.surfaces.map((sf, k) => ({ type: "surface", x: sf.x_m, y: sf.y_m, z: sf.z_m, name: `|a| = ${fmt(sf.accel_ms2, 3)} m/s²`,
          showscale: false, opacity: 0.55 + 0.15 * k, colorscale: [[0, COLORS[k % COLORS.length]], [1, COLORS[k % COLORS.length]]], showlegend: true,
          hovertemplate: `|a| = ${fmt(sf.accel_ms2, 3)} m/s²<br>x %{x:.4g} m, y %{y:.4g} m, z %{z:.4g} m<extra></extra>` })),
        layout: { ...BASE_LAYOUT, height: 440, hovermode: "closest", margin: { l: 0, r: 0, t: 10, b: 0 },
          scene: { aspectmode: "data", xaxis: { title: { text: "x radial [m]" } }, yaxis: { title: { text: "y along-track [m]" } }, zaxis: { title: { text: "z cross-track [m]" } } } },
      }),
    });
  }
  const field = r.plots?.thrust_field;
  if (field?.x_m?.length) {
    figs.push({ id: "thrustfield", nav: `Fig ${field.figure}`, title: `Fig ${field.figure}: ${field.title}`, note: `${field.source}; ${field.assumptions}`, build: () => quiverFigure(field) });
  }
  if (r.dv_ms && typeof r.dv_ms === "object") {
    const keys = ["x", "y", "z"].filter((k) => k in r.dv_ms);
    figs.push({
      id: "dvaxes", nav: "Δv per axis", title: "Δv per axis",
      build: () => ({
        data: [{ type: "bar", x: [...keys.map((k) => `Δv_${k}`), ...("total" in r.dv_ms ? ["total"] : [])], y: [...keys.map((k) => r.dv_ms[k]), ...("total" in r.dv_ms ? [r.dv_ms.total] : [])],
          marker: { color: [...keys.map((_, k) => COLORS[k]), "#444"] }, text: [...keys.map((k) => `${fmt(r.dv_ms[k], 4)} m/s`), ...("total" in r.dv_ms ? [`${fmt(r.dv_ms.total, 4)} m/s`] : [])], textposition: "outside", hovertemplate: "%{x}: %{y:.5g} m/s<extra></extra>" }],
        layout: { ...BASE_LAYOUT, hovermode: "closest", height: 280, showlegend: false, xaxis: axis(""), yaxis: axis("Δv [m/s]") },
      }),
    });
  }
  return figs;
}

function logRange(values) {
  const pos = values.filter((v) => v > 0 && Number.isFinite(v));
  if (!pos.length) return [-1, 1];
  return [Math.log10(Math.min(...pos)) - 0.3, Math.log10(Math.max(...pos)) + 0.3];
}

/** Thrust vectors on a grid (x-z plane) as arrows scaled to the grid spacing. */
function quiverFigure(f) {
  const dx = Math.abs(f.x_m[1] - f.x_m[0]) || 1, dz = Math.abs(f.z_m[1] - f.z_m[0]) || 1;
  let amax = 0;
  f.a_x_ms2.forEach((row, i) => row.forEach((ax, j) => { amax = Math.max(amax, Math.hypot(ax, f.a_z_ms2[i][j])); }));
  const scale = 0.9 * Math.min(dx, dz) / (amax || 1);
  const lx = [], lz = [], tipx = [], tipz = [], ang = [], mag = [];
  // a_x_ms2[i][j]: i indexes z, j indexes x (the result's grid convention: rows follow z_m)
  f.a_x_ms2.forEach((row, i) => row.forEach((ax, j) => {
    const az = f.a_z_ms2[i][j], x0 = f.x_m[j], z0 = f.z_m[i];
    const x1 = x0 + scale * ax, z1 = z0 + scale * az;
    lx.push(x0, x1, null); lz.push(z0, z1, null); tipx.push(x1); tipz.push(z1);
    ang.push(90 - (Math.atan2(az, ax) * 180) / Math.PI); mag.push(Math.hypot(ax, az));
  }));
  return {
    data: [
      { type: "scatter", mode: "lines", x: lx, y: lz, line: { color: "#1f5fa8", width: 1.2 }, hoverinfo: "skip", name: "a (x, z)", showlegend: false },
      { type: "scatter", mode: "markers", x: tipx, y: tipz, marker: { symbol: "arrow", size: 8, angle: ang, color: mag, colorscale: "Viridis", showscale: true, colorbar: { title: { text: "|a| [m/s²]" }, thickness: 10 } },
        hovertemplate: "|a| = %{marker.color:.3e} m/s²<extra></extra>", showlegend: false },
      { type: "scatter", mode: "markers", x: [0], y: [0], marker: { symbol: "square", size: 8, color: "#333" }, name: "target", showlegend: false },
    ],
    layout: { ...BASE_LAYOUT, hovermode: "closest", height: 420, xaxis: axis("x radial [m]"), yaxis: axis("z cross-track [m]", { scaleanchor: "x", scaleratio: 1 }) },
  };
}

// --- summary ------------------------------------------------------------------------------------

/** Headline numbers of a result, each with its unit: [[label, text]]. */
export function summaryRows(r, status) {
  const rows = [];
  const t = r.t_s || [];
  const span = t.length ? t[t.length - 1] - t[0] : 0;
  if (r.status && r.status !== "succeeded") rows.push(["status", r.status]);
  rows.push(["span", span >= 86400 ? `${fmt(span / 86400, 5)} days` : `${fmt(span, 5)} s (${fmt(span / 86400, 3)} d)`]);
  rows.push(["samples", `${t.length} (plotted)`]);
  const last = (a) => (a && a.length ? a[a.length - 1] : null);
  if (r.periapsis_alt_km) rows.push(["end periapsis alt.", `${fmt(last(r.periapsis_alt_km), 5)} km`]);
  if (r.node_error_deg) rows.push(["end node error", `${fmt(last(r.node_error_deg), 4)} deg`]);
  if (r.inclination_error_deg) rows.push(["end incl. error", `${fmt(last(r.inclination_error_deg), 4)} deg`]);
  if (typeof r.dv_ms === "number") rows.push(["Δv", `${fmt(r.dv_ms, 5)} m/s`]);
  if (r.dv_ms && typeof r.dv_ms === "object" && "total" in r.dv_ms) rows.push(["Δv total", `${fmt(r.dv_ms.total, 5)} m/s`]);
  if (typeof r.propellant_kg === "number") rows.push(["propellant", `${fmt(r.propellant_kg, 5)} kg`]);
  if (typeof r.thrust_mean_N === "number") rows.push(["mean thrust", `${fmt(r.thrust_mean_N, 4)} N`]);
  if (typeof r.thrust_max_N === "number") rows.push(["max thrust", `${fmt(r.thrust_max_N, 4)} N`]);
  if (typeof r.thrust_max_t_s === "number") rows.push(["max thrust at", timeText(r.thrust_max_t_s)]);
  if (r.summary?.verdict) rows.push(["verdict", r.summary.verdict]);
  if (typeof r.summary?.thrust_floor_N === "number") rows.push(["thrust floor", `${fmt(r.summary.thrust_floor_N, 4)} N`]);
  if (typeof r.summary?.dv_floor_ms === "number") rows.push(["Δv floor", `${fmt(r.summary.dv_floor_ms, 4)} m/s`]);
  if (typeof r.summary?.propellant_per_year_kg === "number") rows.push(["propellant / year", `${fmt(r.summary.propellant_per_year_kg, 4)} kg`]);
  if (typeof r.summary?.mass_end_kg === "number") rows.push(["end mass", `${fmt(r.summary.mass_end_kg, 7)} kg`]);
  if (r.arcs?.length) rows.push(["arcs converged", `${r.arcs.filter((a) => a.converged).length} / ${r.arcs.length}`]);
  if (typeof r.summary?.iterations_mean === "number") rows.push(["mean iterations", `${fmt(r.summary.iterations_mean, 3)} per arc`]);
  if (r.budget?.dv_gimballed_ms !== undefined) rows.push(["Δv gimballed", `${fmt(r.budget.dv_gimballed_ms, 5)} m/s`]);
  if (r.budget?.thrust_max_N !== undefined) rows.push(["peak thrust", `${fmt(r.budget.thrust_max_N, 4)} N`]);
  if (r.geometry?.range_max_m !== undefined) rows.push(["range", `${fmt(r.geometry.range_min_m, 4)} … ${fmt(r.geometry.range_max_m, 4)} m`]);
  if (r.orbit?.period_s !== undefined) rows.push(["target period", `${fmt(r.orbit.period_s / 3600, 5)} h`]);
  for (const [k, label] of [["cw", "CW check max |Δr|"], ["nonlinear", "nonlinear max |Δr|"]]) {
    const v = r.verification?.[k]?.max_position_error_m;
    if (v !== undefined) rows.push([label, `${fmt(v, 3)} m`]);
  }
  const times = status ? runTimes(status) : {};   // defined in jobs.js, as the jobs list shows them
  if (times.run_s !== null && times.run_s !== undefined) rows.push(["run time", `${fmt(times.run_s, 4)} s`]);
  if (typeof r.stats?.wall_s === "number") rows.push(["computing", `${fmt(r.stats.wall_s, 4)} s`]);
  if (times.queue_s !== null && times.queue_s !== undefined) rows.push(["queue wait", `${fmt(times.queue_s, 3)} s`]);
  if (r.stats?.steps !== undefined) rows.push(["integrator steps", `${r.stats.steps}`]);
  return rows;
}

// --- rendering --------------------------------------------------------------------------------

/**
 * Draws every figure of ``result`` into ``container``: the first at once, the rest one per frame.
 * Resolves when all are drawn; ``onFirst(ms)`` gets the time from the call to the first plot drawn.
 */
export async function renderResult(container, result, { status = null, onFirst } = {}) {
  const start = performance.now();
  container.replaceChildren();
  const summary = el("dl", { class: "summary" }, summaryRows(result, status).map(([k, v]) => el("div", { class: "summary-item" }, el("dt", { text: k }), el("dd", { text: v }))));
  container.append(summary);
  for (const item of summary.querySelectorAll(".summary-item")) {
    if (item.querySelector("dt").textContent === "verdict") item.classList.add(`verdict-${item.querySelector("dd").textContent}`);
    if (/run time|computing|queue wait/.test(item.querySelector("dt").textContent)) item.title = RUN_TIME_NOTE;
  }
  const panel = feasibilityPanel(result);
  if (panel) container.append(panel);
  const modes = mergedModes(result.modes);
  if (modes.length) {
    container.append(el("div", { class: "mode-legend", "aria-label": "controller modes" },
      el("span", { text: "Controller modes:" }),
      [...new Set(modes.map((m) => m.mode))].map((m) => el("span", { class: "mode-chip" }, el("i", { style: `background:${modeColor(m).replace(/[\d.]+\)$/, "0.6)")}` }), document.createTextNode(m)))));
  }
  setFigureWidth(container.clientWidth);
  const figs = figuresFor(result);
  // figure index: jumps within the results panel (keeps the page's #job=... hash, so a reload reopens the job)
  const jump = (ev, id) => { ev.preventDefault(); const p = document.getElementById(`plot-${id}`); p?.scrollIntoView({ block: "start" }); p?.focus({ preventScroll: true }); };
  const nav = el("nav", { class: "figure-nav", "aria-label": "figures" },
    panel ? el("a", { href: "#feasibility", text: "Feasibility", onclick: (ev) => { ev.preventDefault(); panel.scrollIntoView({ block: "start" }); } }) : null,
    figs.map((f) => el("a", { href: `#plot-${f.id}`, text: f.nav || f.title, onclick: (ev) => jump(ev, f.id) })));
  container.append(nav);
  const cards = figs.map((f) => {
    const plot = el("div", { class: "plot", id: `plot-${f.id}`, "data-figure": f.id, role: "img", "aria-label": f.title, tabindex: "-1" });
    const card = el("section", { class: "figure-card", "aria-labelledby": `title-${f.id}` },
      el("header", {}, el("h3", { id: `title-${f.id}`, text: f.title }), f.note ? el("span", { class: "figure-note", text: f.note }) : null), plot);
    container.append(card);
    return { f, plot };
  });
  if (result.events?.length) container.append(eventsTable(result.events));
  let firstMs = null;
  for (let k = 0; k < cards.length; k++) {
    const { f, plot } = cards[k];
    const fig = f.build();
    if (fig.layout.height && fig.layout.height < 200) plot.style.minHeight = `${fig.layout.height}px`;  // a short timeline keeps no blank space
    await Plotly.newPlot(plot, fig.data, fig.layout, PLOT_CONFIG);
    if (fig.axisChoices) plot.previousElementSibling.append(axisButtons(plot, fig.axisChoices));
    plot.dataset.rendered = "true";
    if (k === 0) {
      firstMs = performance.now() - start;
      onFirst?.(firstMs);
    }
    await new Promise((resolve) => requestAnimationFrame(() => resolve()));
  }
  container.dataset.rendered = "true";
  return { firstMs, figures: figs.map((f) => f.id) };
}

/** A small segmented control (e.g. log / linear) that relayouts ``plot``. */
function axisButtons(plot, { label, active, options }) {
  const group = el("span", { class: "axis-buttons", role: "group", "aria-label": label }, el("span", { class: "axis-buttons-label", text: `${label}:` }));
  for (const [name, update] of Object.entries(options)) {
    const b = el("button", { type: "button", class: "small", "data-axis": name, "aria-pressed": String(name === active), text: name,
      onclick: () => { Plotly.relayout(plot, update); for (const x of group.querySelectorAll("button")) x.setAttribute("aria-pressed", String(x === b)); } });
    group.append(b);
  }
  return group;
}

function eventsTable(events) {
  const rows = events.slice(0, 300);
  return el("section", { class: "figure-card" },
    el("header", {}, el("h3", { text: `Events (${events.length}${events.length > rows.length ? `, first ${rows.length} shown` : ""})` })),
    el("div", { class: "table-scroll" }, el("table", { class: "data-table" },
      el("thead", {}, el("tr", {}, ["type", "t [days]", "t [s]", "value [deg]", "direction"].map((h) => el("th", { scope: "col", text: h })))),
      el("tbody", {}, rows.map((e) => el("tr", {},
        el("td", { text: e.type }), el("td", { class: "num", text: fmt(e.t_s / 86400, 7) }), el("td", { class: "num", text: fmt(e.t_s, 8) }),
        el("td", { class: "num", text: fmt(e.value_deg, 6) }), el("td", { text: e.direction === 1 || e.direction === "up" ? "ascending ↑" : e.direction === -1 || e.direction === "down" ? "descending ↓" : String(e.direction ?? "—") })))))));
}

/** Purges plotly figures inside ``container`` (frees WebGL contexts and listeners). */
export function purgePlots(container) {
  for (const p of container.querySelectorAll(".plot")) { try { Plotly.purge(p); } catch { /* not a plot */ } }
}
