// Live histories of a running job: polls GET /api/jobs/{id}/partial?since=k and grows the element,
// error and thrust plots in place (Plotly.extendTraces) until the job ends; the finished result
// then replaces them. The partial samples are the result's own (same keys and units), so the live
// figures are the final ones, drawn as far as the run has got.

import { api } from "./api.js";
import { historyGrid, PLOT_CONFIG, setFigureWidth } from "./plots.js";
import { el } from "./schema_form.js";
import { timeAxis } from "./units.js";

/* global Plotly */

const POLL_MS = 600;
const ACTIVE = new Set(["queued", "running"]);

/** The live figures and their panels: [title, history getter]; a panel is drawn when its history exists. */
const LIVE_FIGURES = [
  { id: "elements", title: "Osculating elements so far (inertial frame)", columns: 2, panels: [
    ["a [km]", (h) => h.elements?.a_km], ["e [–]", (h) => h.elements?.e],
    ["i [deg]", (h) => h.elements?.i_deg], ["Ω [deg]", (h) => h.elements?.raan_deg]] },
  { id: "errors", title: "Node and inclination errors so far", panels: [
    ["node error [deg]", (h) => h.node_error_deg], ["inclination error [deg]", (h) => h.inclination_error_deg]] },
  { id: "thrust", title: "Thrust and Δv so far", panels: [
    ["|F| [N]", (h) => h.thrust_N], ["Δv [m/s]", (h) => h.dv_cumulative_ms]] },
  { id: "periapsis", title: "Periapsis altitude so far", panels: [["periapsis altitude [km]", (h) => h.periapsis_alt_km]] },
];

function liveLog() {
  window.orbitdeck = window.orbitdeck || {};
  return (window.orbitdeck.liveUpdates = window.orbitdeck.liveUpdates || []);
}

/** Figures with their drawable panels for the first block of histories. */
function chooseFigures(h) {
  return LIVE_FIGURES.map((f) => ({ ...f, panels: f.panels.filter(([, get]) => Array.isArray(get(h))) }))
    .filter((f) => f.panels.length && !(f.id === "periapsis" && Array.isArray(h.thrust_N)));
}

/**
 * Follows job ``jobId`` into ``container`` until it ends. ``spanS``: the simulated span [s] (fixes the
 * time axis, so the curves grow across it); ``onReport(live)``: every answer of the partial route
 * (phase text, ETA, progress). Returns {stop()}.
 */
export function watchLive(container, jobId, { spanS = 0, onReport } = {}) {
  const tAxis = timeAxis(spanS);
  const xRange = [0, spanS * tAxis.scale];
  let since = 0, stopped = false, timer = null, drawn = null;

  const scaled = (t) => t.map((v) => v * tAxis.scale);

  async function draw(h) {
    const figs = chooseFigures(h);
    const cards = figs.map((f) => {
      const plot = el("div", { class: "plot live-plot", id: `live-${f.id}`, "data-live": f.id, role: "img", "aria-label": f.title });
      return { f, plot, card: el("section", { class: "figure-card" }, el("header", {}, el("h3", { text: f.title }),
        el("span", { class: "figure-note", text: "live: growing as the job runs; the full result replaces it" })), plot) };
    });
    container.replaceChildren(el("p", { class: "live-note", id: "live-note", text: "Partial histories of the running job (the samples it has computed so far)." }),
      ...cards.map((c) => c.card));
    setFigureWidth(container.clientWidth);
    for (const { f, plot } of cards) {
      const fig = historyGrid(h.t_s, tAxis, f.panels.map(([title, get]) => ({ y: get(h), title })), { columns: f.columns || 1 });
      for (const key of Object.keys(fig.layout)) {
        if (/^xaxis\d*$/.test(key)) fig.layout[key] = { ...fig.layout[key], range: xRange, autorange: false };
        if (/^yaxis\d*$/.test(key)) { const { range, ...rest } = fig.layout[key]; fig.layout[key] = { ...rest, autorange: true }; }
      }
      await Plotly.newPlot(plot, fig.data, fig.layout, PLOT_CONFIG);
    }
    return cards;
  }

  async function grow(h) {
    if (!drawn) { drawn = await draw(h); return; }
    for (const { f, plot } of drawn) {
      const x = scaled(h.t_s);
      await Plotly.extendTraces(plot, { x: f.panels.map(() => x), y: f.panels.map(([, get]) => get(h) || x.map(() => null)) }, f.panels.map((_, k) => k));
    }
  }

  async function tick() {
    if (stopped) return;
    let live = null;
    try { live = await api.partial(jobId, since); } catch { /* the service is busy or restarting: try again */ }
    if (stopped) return;
    if (live) {
      onReport?.(live);
      if (live.histories?.t_s?.length) {
        await grow(live.histories);
        liveLog().push({ id: jobId, next: live.next, samples: live.histories.t_s.length, t: performance.now(), status: live.status, text: live.text, eta_s: live.eta_s });
        container.dataset.liveUpdates = String(Number(container.dataset.liveUpdates || 0) + 1);
      }
      since = live.next;
      if (!ACTIVE.has(live.status)) return;
    }
    timer = setTimeout(tick, POLL_MS);
  }

  delete container.dataset.liveUpdates;
  tick();
  return { stop() { stopped = true; clearTimeout(timer); } };
}
