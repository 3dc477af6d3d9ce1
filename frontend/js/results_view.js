// Loads one job's result and draws it; used by the editor page and the shared page alike.
// Timing: ``fetch`` = request to parsed JSON, ``firstPlot`` = parsed JSON to the first figure drawn
// (issue 6 target: <= 1 s for a 50-day result). Both are kept on <body data-*> and in
// window.orbitdeck.timings so tests and people can read them.

import { renderResult, purgePlots } from "./plots.js";
import { el } from "./schema_form.js";

export const PLOT_POINTS = 5000;

export function recordTiming(name, ms) {
  window.orbitdeck = window.orbitdeck || {};
  window.orbitdeck.timings = window.orbitdeck.timings || [];
  window.orbitdeck.timings.push({ name, ms });
  document.body.dataset[name] = ms.toFixed(1);
  console.log(`[orbitdeck] ${name} = ${ms.toFixed(1)} ms`);
}

/**
 * fetchResult: () => Promise<result>; container: where figures go.
 * Resolves with {result, fetchMs, firstPlotMs} once every figure is drawn.
 */
export async function loadResult(container, fetchResult, { status } = {}) {
  purgePlots(container);
  delete container.dataset.rendered;  // set again once this result's figures are all drawn
  container.replaceChildren(el("p", { class: "empty", text: "Loading the result…" }));
  delete document.body.dataset.firstPlotMs;
  const t0 = performance.now();
  const result = await fetchResult();
  const fetchMs = performance.now() - t0;
  recordTiming("resultFetchMs", fetchMs);
  let firstPlotMs = null;
  const t1 = performance.now();
  await renderResult(container, result, {
    status,
    onFirst: (ms) => { firstPlotMs = ms; recordTiming("firstPlotMs", ms); recordTiming("firstPlotTotalMs", fetchMs + ms); },
  });
  window.orbitdeck.allPlotsMs = performance.now() - t1;
  return { result, fetchMs, firstPlotMs };
}

/**
 * Draws and discards one small subplot grid while the page is idle, so plotly's one-time set-up
 * (fonts, style sheets, axis machinery) is done before a result arrives rather than after.
 */
export function warmUpPlotly() {
  const go = async () => {
    if (typeof Plotly === "undefined") return;
    const div = el("div", { style: "position:absolute;left:-10000px;top:0;width:600px;height:300px", "aria-hidden": "true" });
    document.body.append(div);
    try {
      await Plotly.newPlot(div, [{ x: [0, 1], y: [0, 1] }, { x: [0, 1], y: [1, 0], xaxis: "x2", yaxis: "y2" }],
        { grid: { rows: 1, columns: 2, pattern: "independent" }, hovermode: "x unified" }, { responsive: true });
      Plotly.purge(div);
    } finally { div.remove(); }
  };
  if (document.readyState === "complete") setTimeout(go, 0);
  else window.addEventListener("load", () => setTimeout(go, 0), { once: true });
}

export function showError(container, title, err) {
  const diag = err?.diagnostic || err?.detail?.diagnostic;
  container.replaceChildren(el("div", { class: "error-box", role: "alert" },
    el("strong", { text: title }), el("div", { text: err?.msg || err?.message || String(err) }),
    diag ? el("pre", { text: typeof diag === "string" ? diag : JSON.stringify(diag, null, 2) }) : null));
}
