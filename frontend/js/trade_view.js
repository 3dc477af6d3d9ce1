// Design space tab: trade maps (mass × thruster, inclination × thrust, altitude × inclination) and
// the inverse design ("find settings"). Maps and designs run on the service (POST /api/trades,
// /api/designs); every numerical cell or trial is a child job: hover shows its numbers, a click opens
// it in the Results tab (window.orbitdeck.openJob, set by the editor). Render time of each map is
// kept in <body data-trade-render-ms> and window.orbitdeck.timings.

import { api } from "./api.js";
import { recordTiming } from "./results_view.js";
import { el } from "./schema_form.js";
import { PLOT_CONFIG } from "./plots.js";

const ACTIVE = new Set(["queued", "running"]);
const $ = (id) => document.getElementById(id);
const num = (x, d = 4) => (x === null || x === undefined || Number.isNaN(x) ? "–" : Number(x).toPrecision(d));
const state = { study: null, kind: null, timer: null };

async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json", Accept: "application/json" }, body: JSON.stringify(body) });
  const data = await r.json().catch(() => ({}));
  if (!r.ok) {
    const d = data.detail;
    throw new Error(Array.isArray(d) ? d.map((e) => `${e.loc}: ${e.msg}`).join("; ") : (d || r.statusText));
  }
  return data;
}

const getJson = (url) => fetch(url, { headers: { Accept: "application/json" } }).then((r) => r.json());
const editorSpec = () => window.orbitdeck?.currentSpec?.() || null;
const openJob = (id) => id && window.orbitdeck?.openJob?.(id);
const numbers = (text) => text.split(/[,\s]+/).filter(Boolean).map(Number);

function thrusterList(text) {
  // "NEXT, 2x NASA-457M" -> [{thruster, count}]
  return text.split(",").map((s) => s.trim()).filter(Boolean).map((s) => {
    const m = s.match(/^(\d+)\s*[x×]\s*(.+)$/);
    return m ? { thruster: m[2].trim(), count: Number(m[1]) } : { thruster: s, count: 1 };
  });
}

function field(id, label, value, hint = "") {
  return el("label", { class: "trade-field" }, el("span", { text: label }), el("input", { id, type: "text", value, title: hint }));
}

function build(panel) {
  const mapSel = el("select", { id: "trade-map" },
    el("option", { value: "mass-thruster", text: "mass × thruster (child runs of the editor's control spec)" }),
    el("option", { value: "inclination-thrust", text: "inclination × thrust floor (analytic + short runs)" }),
    el("option", { value: "altitude-inclination", text: "altitude × inclination floor (analytic, instant)" }));
  panel.replaceChildren(
    el("div", { class: "panel-section" },
      el("h3", { text: "Ready studies" }),
      el("div", { class: "row" }, el("select", { id: "study-preset", class: "grow", "aria-label": "Design-space preset" }),
        el("button", { type: "button", id: "study-preset-run", text: "Run preset", onclick: runPreset })),
      el("div", { class: "run-message", id: "study-preset-notes", text: "" })),
    el("div", { class: "panel-section" },
      el("h3", { text: "Trade map" }),
      el("div", { class: "trade-form" }, el("label", { class: "trade-field" }, el("span", { text: "map" }), mapSel),
        field("trade-masses", "masses [kg]", "300, 600, 1000, 2000"),
        field("trade-thrusters", "thrusters (catalog, n×)", "NSTAR-Dawn, NEXT, BPT-4000, NASA-457M"),
        field("trade-incl", "numerical inclinations [deg]", "80, 90, 100, 120, 150"),
        field("trade-alt", "altitudes [km] min, max, count", "20, 500, 100"),
        field("trade-alt-incl", "inclinations [deg] min, max, count", "80, 150, 100"),
        el("button", { type: "button", id: "trade-run", class: "primary", text: "Run map", onclick: runMap })),
      el("div", { class: "run-message", text: "Mass × thruster and the numerical inclination cells run the spec in the editor (a control spec with inertial elements); hover a cell for its numbers, click it to open the child job." })),
    el("div", { class: "panel-section" },
      el("h3", { text: "Find settings (inverse design)" }),
      el("div", { class: "trade-form" },
        field("design-node", "node error ≤ [deg]", "0.1"), field("design-incl", "inclination error ≤ [deg]", "0.05"),
        field("design-peri", "periapsis band [km] (min, max; optional)", ""), field("design-days", "over [days]", "1"),
        field("design-w3", "w3 range (low, high; log)", "0.2, 100"),
        field("design-lat", "switching latitude range [deg] (optional)", ""),
        field("design-trials", "most trials", "20"),
        el("button", { type: "button", id: "design-run", class: "primary", text: "Find settings", onclick: runDesign })),
      el("div", { class: "run-message", text: "The thruster and masses come from the editor's propulsion block; each trial is a child control job (served from the cache when identical)." })),
    el("div", { class: "row" }, el("span", { id: "trade-status", class: "run-message grow", role: "status", text: "" }),
      el("button", { type: "button", id: "trade-cancel", class: "danger small", text: "Cancel", disabled: true, onclick: cancel }),
      el("a", { id: "trade-csv", class: "button small", href: "#", download: true, text: "CSV" }),
      el("a", { id: "trade-json", class: "button small", href: "#", download: true, text: "JSON" })),
    el("div", { class: "figure-card" }, el("header", {}, el("h3", { id: "trade-title", text: "No map yet" })),
      el("div", { class: "plot", id: "trade-plot", style: "min-height:420px" })),
    el("div", { id: "trade-table", class: "table-scroll" }));
}

async function fillPresets() {
  const list = await getJson("/api/design-space/presets").catch(() => []);
  state.presets = new Map(list.map((p) => [p.name, p]));
  const sel = $("study-preset");
  sel.replaceChildren(...list.map((p) => el("option", { value: p.name, text: `${p.name} — ${p.title}` })));
  const note = () => { $("study-preset-notes").textContent = state.presets.get(sel.value)?.notes || ""; };
  sel.addEventListener("change", note);
  note();
}

async function runPreset() {
  const p = state.presets?.get($("study-preset").value);
  if (!p) return;
  try {
    const s = await post(p.kind === "design" ? "/api/designs" : "/api/trades", p.request);
    follow(p.kind, s.id);
  } catch (err) { status(`Refused: ${err.message}`, true); }
}

function baseSpec() {
  const spec = editorSpec();
  if (!spec || spec.kind !== "control") throw new Error("load a control spec in the editor first (e.g. a thruster-* preset)");
  return spec;
}

async function runMap() {
  const map = $("trade-map").value;
  let body = { kind: "trade", map };
  try {
    if (map === "mass-thruster") body = { ...body, base: baseSpec(), masses_kg: numbers($("trade-masses").value), thrusters: thrusterList($("trade-thrusters").value) };
    if (map === "inclination-thrust") body = { ...body, base: baseSpec(), numeric_inclinations_deg: numbers($("trade-incl").value) };
    if (map === "altitude-inclination") {
      const [hmin, hmax, hn] = numbers($("trade-alt").value);
      const [imin, imax, inn] = numbers($("trade-alt-incl").value);
      body = { ...body, altitudes_km: { min: hmin, max: hmax, count: hn }, inclinations_deg: { min: imin, max: imax, count: inn } };
    }
    const s = await post("/api/trades", body);
    follow("trade", s.id);
  } catch (err) { status(`Refused: ${err.message}`, true); }
}

async function runDesign() {
  try {
    const base = baseSpec();
    const [w3lo, w3hi] = numbers($("design-w3").value);
    const variables = { w3: { low: w3lo, high: w3hi, log: true } };
    const lat = numbers($("design-lat").value);
    if (lat.length === 2) variables.switch_latitude_deg = { low: lat[0], high: lat[1] };
    const requirements = { node_error_max_deg: Number($("design-node").value), inclination_error_max_deg: Number($("design-incl").value), duration_days: Number($("design-days").value) };
    const peri = numbers($("design-peri").value);
    if (peri.length === 2) Object.assign(requirements, { periapsis_alt_min_km: peri[0], periapsis_alt_max_km: peri[1] });
    const s = await post("/api/designs", { kind: "design", base, requirements, variables, max_trials: Number($("design-trials").value) });
    follow("design", s.id);
  } catch (err) { status(`Refused: ${err.message}`, true); }
}

function status(text, error = false) {
  const s = $("trade-status");
  s.textContent = text;
  s.classList.toggle("error", error);
}

/** Show study ``id`` and poll it until it ends. Exported for tests and links (#trade=<id>). */
export function follow(kind, id) {
  clearTimeout(state.timer);
  state.kind = kind;
  state.study = id;
  $("trade-csv").href = `/api/${kind}s/${id}/export/csv`;
  $("trade-json").href = `/api/${kind}s/${id}/export/json`;
  const poll = async () => {
    const st = await getJson(`/api/${kind}s/${id}`);
    if (state.study !== id) return;
    status(`${kind} ${id.slice(0, 12)}: ${st.status}, ${Math.round(100 * (st.progress || 0))} % — ${st.message}`);
    $("trade-cancel").disabled = !ACTIVE.has(st.status);
    await draw(kind, st);
    if (ACTIVE.has(st.status)) state.timer = setTimeout(poll, 1000);
  };
  poll();
}

async function cancel() {
  if (!state.study) return;
  try { await post(`/api/${state.kind}s/${state.study}/cancel`, {}); } catch (err) { status(`Cancel failed: ${err.message}`, true); }
}

async function draw(kind, st) {
  const plot = $("trade-plot");
  const t0 = performance.now();
  const fig = kind === "design" ? designFigure(st) : st.map === "mass-thruster" ? massFigure(st)
    : st.map === "inclination-thrust" ? inclinationFigure(st) : altitudeFigure(st);
  $("trade-title").textContent = fig.title;
  await Plotly.react(plot, fig.data, { margin: { t: 20, r: 20, b: 55, l: 80 }, hovermode: "closest", ...fig.layout }, PLOT_CONFIG);
  const ms = performance.now() - t0;
  recordTiming("tradeRenderMs", ms);
  plot.dataset.rendered = st.id;
  plot.dataset.cells = String(fig.cells);
  if (!plot.dataset.wired) {
    plot.on("plotly_click", (ev) => openJob(ev.points?.[0]?.customdata?.[0]));
    plot.dataset.wired = "1";
  }
  table(kind, st);
}

function massFigure(st) {
  const { masses_kg: masses, thrusters } = st.axes;
  const z = thrusters.map(() => masses.map(() => null));
  const text = thrusters.map(() => masses.map(() => ""));
  const custom = thrusters.map(() => masses.map(() => [null, ""]));
  for (const c of st.cells) {
    const o = c.outcome || {};
    z[c.row][c.col] = c.status === "succeeded" ? (o.verdict === "feasible" ? 1 : 0) : null;
    text[c.row][c.col] = c.status === "succeeded" ? `${num(o.thrust_peak_to_available, 3)}×<br>${num(o.propellant_per_year_kg, 3)} kg/yr` : c.status;
    const why = c.status === "succeeded" ? (o.reasons || []).join("; ") : (c.error || c.status);
    custom[c.row][c.col] = [c.job_id, `${c.label}<br>verdict: ${o.verdict || c.status}<br>peak / thruster max: ${num(o.thrust_peak_to_available)}<br>peak thrust: ${num(o.thrust_peak_N)} N (floor ${num(o.thrust_floor_N)} N)<br>propellant: ${num(o.propellant_per_year_kg)} kg per year<br>feasible below ${num(o.mass_feasible_max_kg)} kg<br>${why}`];
  }
  return {
    title: `Mass × thruster: verdict (green feasible), peak thrust / thruster maximum, propellant per year`,
    cells: st.cells.length,
    data: [{ type: "heatmap", x: masses.map((m) => `${m}`), y: thrusters, z, text, texttemplate: "%{text}", customdata: custom,
      hovertemplate: "%{customdata[1]}<extra></extra>", zmin: 0, zmax: 1, showscale: false,
      colorscale: [[0, "#f4c7c3"], [0.5, "#f4c7c3"], [0.5, "#b7e1cd"], [1, "#b7e1cd"]], xgap: 2, ygap: 2 }],
    layout: { xaxis: { title: { text: "initial (wet) mass [kg]" }, type: "category" }, yaxis: { title: { text: "thruster" }, type: "category" } },
  };
}

function inclinationFigure(st) {
  const a = st.analytic;
  const colors = ["#1f5fa8", "#888", "#2a9d8f", "#e76f51", "#8e44ad", "#333"];
  const data = Object.entries(a.curves).map(([model, c], k) => ({
    type: "scatter", mode: "lines", name: `floor, ${model}`, x: a.inclinations_deg, y: c.thrust_floor_N, line: { color: colors[k % colors.length] },
    customdata: c.dv_floor_per_day_ms.map((dv, j) => [null, `${model}: i = ${num(a.inclinations_deg[j])} deg<br>thrust floor ${num(c.thrust_floor_N[j])} N at ${a.mass_kg} kg<br>Δv floor ${num(dv)} m/s per day<br>natural node rate ${num(c.node_rate_natural_deg_per_day[j])} deg/day`]),
    hovertemplate: "%{customdata[1]}<extra></extra>",
  }));
  const [first, c0] = Object.entries(a.curves)[0];
  // the Δv floor is the thrust floor × 86400·2/(π m): one curve on a right axis carries its scale
  data.push({ type: "scatter", mode: "lines", name: `Δv floor, ${first}`, x: a.inclinations_deg, y: c0.dv_floor_per_day_ms, yaxis: "y2",
    line: { color: colors[0], width: 0 }, opacity: 0, hoverinfo: "skip", showlegend: false });
  const done = st.cells.filter((c) => c.outcome);
  data.push({ type: "scatter", mode: "markers", name: "numerical runs (full model)", marker: { size: 10, color: "#d62828", symbol: "diamond" },
    x: done.map((c) => c.parameters.i_deg), y: done.map((c) => c.outcome.thrust_floor_numeric_N),
    customdata: done.map((c) => [c.job_id, `${c.label}<br>measured node rate ${num(c.outcome.node_rate_measured_deg_per_day)} deg/day (analytic ${num(c.outcome.node_rate_analytic_deg_per_day)})<br>numerical floor ${num(c.outcome.thrust_floor_numeric_N)} N, Δv ${num(c.outcome.dv_floor_numeric_per_day_ms)} m/s per day${c.check ? `<br>drift / Sun-synchronous rate: ${num(c.outcome.drift_to_sun_synchronous, 5)}` : ""}<br>click: open the run`]),
    hovertemplate: "%{customdata[1]}<extra></extra>" });
  // both axes from 0 to the highest floor shown, the right one in Δv units (same curve, other unit)
  const ymax = 1.05 * Math.max(...data.filter((t) => t.yaxis !== "y2").flatMap((t) => t.y).filter(Number.isFinite), 1e-12);
  const k = c0.thrust_floor_N.findIndex((f) => f > 0);
  const perN = k >= 0 ? c0.dv_floor_per_day_ms[k] / c0.thrust_floor_N[k] : 1;
  const shapes = Object.entries(a.curves).filter(([, c]) => c.sun_synchronous_inclination_deg).map(([, c], k) => ({
    type: "line", x0: c.sun_synchronous_inclination_deg, x1: c.sun_synchronous_inclination_deg, yref: "paper", y0: 0, y1: 1, line: { dash: "dot", width: 1, color: colors[k % colors.length] } }));
  return { title: `Thrust floor at ${a.mass_kg} kg vs inclination (dotted: natural Sun-synchronous inclination of each model)`, cells: st.cells.length, data,
    layout: { shapes, xaxis: { title: { text: "inclination [deg]" } }, yaxis: { title: { text: `thrust floor [N] at ${a.mass_kg} kg` }, range: [0, ymax] },
      yaxis2: { title: { text: "Δv floor [m/s per day]" }, overlaying: "y", side: "right", range: [0, ymax * perN], showgrid: false },
      margin: { t: 20, r: 80, b: 55, l: 80 }, legend: { orientation: "h", y: -0.2 } } };
}

function altitudeFigure(st) {
  const data = [{ type: "heatmap", x: st.inclinations_deg, y: st.altitudes_km, z: st.thrust_floor_N, colorbar: { title: { text: "N" } }, colorscale: "Viridis",
    customdata: st.dv_floor_per_year_ms, hovertemplate: "altitude %{y:.4g} km, i = %{x:.4g} deg<br>thrust floor %{z:.4g} N<br>Δv floor %{customdata:.4g} m/s per year<extra></extra>" },
  { type: "scatter", mode: "lines", name: "natural Sun-synchronous", x: st.sun_synchronous_inclination_deg, y: st.altitudes_km, line: { color: "#fff", dash: "dot" }, hoverinfo: "skip" }];
  return { title: `Thrust floor at ${st.mass_kg} kg over altitude × inclination (${st.cells_count} cells; ${st.model_text})`, cells: st.cells_count, data,
    layout: { xaxis: { title: { text: "inclination [deg]" }, range: [st.inclinations_deg[0], st.inclinations_deg.at(-1)] },
      yaxis: { title: { text: "altitude [km]" }, range: [st.altitudes_km[0], st.altitudes_km.at(-1)] }, showlegend: false } };
}

function designFigure(st) {
  const done = (st.trials || []).filter((t) => t.outcome);
  const label = (t) => Object.entries(t.values).map(([k, v]) => `${k} = ${num(v)}`).join(", ");
  return {
    title: `Inverse design: requirement margin vs propellant — ${st.message}`, cells: done.length,
    data: [true, false].map((meets) => {
      const ts = done.filter((t) => t.outcome.meets === meets);
      return { type: "scatter", mode: "markers", name: meets ? "meets" : "fails", x: ts.map((t) => t.outcome.propellant_kg), y: ts.map((t) => 100 * t.outcome.margin),
        marker: { size: ts.map((t) => (t.index === st.best ? 16 : 9)), color: meets ? "#2a9d8f" : "#d62828" },
        customdata: ts.map((t) => [t.job_id, `trial ${t.index} (${t.stage}${t.cached ? ", cached" : ""}): ${label(t)}<br>propellant ${num(t.outcome.propellant_kg)} kg, margin ${num(100 * t.outcome.margin, 3)} %<br>node error ${num(t.outcome.node_error_max_deg)} deg, inclination error ${num(t.outcome.inclination_error_max_deg)} deg${t.outcome.blocking.length ? `<br>${t.outcome.blocking.join("; ")}` : ""}`]),
        hovertemplate: "%{customdata[1]}<extra></extra>" };
    }),
    layout: { xaxis: { title: { text: "propellant [kg]" } }, yaxis: { title: { text: "requirement margin [%]" }, zeroline: true } },
  };
}

function table(kind, st) {
  const rows = kind === "design" ? st.trials || [] : st.cells || [];
  const head = kind === "design" ? ["trial", "stage", "settings", "status", "propellant [kg]", "node err [deg]", "incl err [deg]", "margin [%]", "meets"]
    : ["cell", "status", "result"];
  const body = rows.map((r) => {
    const o = r.outcome || {};
    const cells = kind === "design"
      ? [r.index, r.stage + (r.cached ? " (cached)" : ""), Object.entries(r.values).map(([k, v]) => `${k}=${num(v)}`).join(" "), r.error || r.status,
        num(o.propellant_kg), num(o.node_error_max_deg), num(o.inclination_error_max_deg), num(100 * o.margin, 3), o.meets === undefined ? "–" : (o.meets ? "yes" : "no")]
      : [r.label, r.error || r.status, o.verdict ? `${o.verdict}, ${num(o.propellant_per_year_kg)} kg/yr` : (o.thrust_floor_numeric_N !== undefined ? `floor ${num(o.thrust_floor_numeric_N)} N` : "")];
    const tr = el("tr", { class: r.index === st.best && kind === "design" ? "best" : null }, ...cells.map((c) => el("td", { text: String(c) })));
    if (r.job_id) { tr.style.cursor = "pointer"; tr.addEventListener("click", () => openJob(r.job_id)); }
    return tr;
  });
  $("trade-table").replaceChildren(el("table", { class: "data" }, el("thead", {}, el("tr", {}, ...head.map((h) => el("th", { text: h })))), el("tbody", {}, ...body)));
}

/** The editor's run bar gets "Find settings…": opens the inverse-design form for the spec being edited. */
function editorButton() {
  const bar = $("validate-button")?.parentElement;
  if (!bar || $("find-settings-button")) return;
  bar.insertBefore(el("button", { type: "button", id: "find-settings-button", title: "Inverse design: the controller settings meeting a requirement at the least propellant",
    text: "Find settings…", onclick: () => { $("tab-trades").click(); $("design-node").scrollIntoView({ block: "center" }); $("design-node").focus(); } }),
  $("validate-button").nextSibling);
}

const panel = $("trade-root");
if (panel) {
  build(panel);
  editorButton();
  fillPresets();
  const m = location.hash.match(/(trade|design)=([\w-]+)/);
  if (m) follow(m[1], m[2]);
  window.orbitdeck = Object.assign(window.orbitdeck || {}, { followStudy: follow });
}
