// The scenario editor page (GET /): preset picker, generated spec form, run with live progress,
// results, 3-D view, compare / sweeps and this browser's jobs list.

import { offerOemFor } from "./exports.js";
import { api, urls, ApiError } from "./api.js";
import { SpecForm, el } from "./schema_form.js";
import { jobIds, sweepIds, watchJob, when, runTimes, RUN_TIME_NOTE, ACTIVE } from "./jobs.js";
import { loadResult, showError, warmUpPlotly, PLOT_POINTS } from "./results_view.js";
import { purgePlots } from "./plots.js";
import { showScene, clearScene } from "./viewer3d.js";
import { availableQuantities, drawCompare, scalarTable, scalarLabel, QUANTITIES, SCALARS, SCALAR_GROUPS } from "./compare.js";
import { fmt } from "./units.js";
import { drawPreview } from "./preview.js";
import { thrusterChoices, couplePropulsion } from "./propulsion_editor.js";
import { deriveName, fallbackName, distinctLabels, overlayLabels } from "./naming.js";
import { FormTools } from "./form_tools.js";
import { watchLive } from "./live_plots.js";
import { attachPresetSearch } from "./preset_search.js";

const $ = (id) => document.getElementById(id);
const META_KEYS = ["title", "source", "notes"];
const DRAFT_KEY = "orbitdeck.draft";
const BASE_KEY = "orbitdeck.base";
const START_PRESET = "thesis-table-5.1-node-only";  // the thesis polar orbit, node-only Controller A, 0.03 day
const SAVED_KEY = "orbitdeck.saved";
export const FORK_KEY = "orbitdeck.fork";
const COMPARE_POINTS = 2000;
const CHECK_DEBOUNCE_MS = 800;  // the service's dry run this long after the last edit

const state = {
  form: null, presets: [], current: null, watcher: null, statuses: new Map(), pendingScene: null,
  compareSelection: new Set(), resultCache: new Map(), pollTimer: null,
};
window.orbitdeck = Object.assign(window.orbitdeck || {}, { state, progressLog: [] });

// --- progress and messages ----------------------------------------------------------------

function setMessage(text, isError = false) {
  const m = $("run-message");
  m.textContent = text;
  m.classList.toggle("error", isError);
}

function setProgress(fraction, status) {
  const pct = Math.max(0, Math.min(100, 100 * (fraction || 0)));
  const bar = $("progress");
  $("progress-fill").style.width = `${pct}%`;
  bar.setAttribute("aria-valuenow", pct.toFixed(1));
  bar.dataset.progress = (pct / 100).toFixed(4);
  bar.dataset.status = status || "";
  bar.classList.toggle("done", status === "succeeded");
  bar.classList.toggle("failed", status === "failed" || status === "cancelled");
  $("progress-text").textContent = `${pct.toFixed(0)} %`;
  state.progressShown = pct / 100;
  window.orbitdeck.progressLog.push({ t: performance.now(), progress: pct / 100, status });
}

// --- spec helpers ---------------------------------------------------------------------------

function stripMeta(spec) {
  const out = { ...spec };
  for (const k of META_KEYS) delete out[k];
  return out;
}

function loadSpec(spec, { source = "", label = null } = {}) {
  const kind = spec.kind && state.form.kinds.has(spec.kind) ? spec.kind : [...state.form.kinds.keys()][0];
  if (spec.kind && !state.form.kinds.has(spec.kind)) setMessage(`This service has no job kind "${spec.kind}"; allowed: ${[...state.form.kinds.keys()].join(", ")}.`, true);
  $("kind-select").value = kind;
  state.form.render(kind, stripMeta(spec));
  afterRender();
  if (label !== null) setBase(label);
  state.nameEdited = false;
  syncName();
  refreshSweepPaths();
  saveDraft();
  schedulePreview();
  if (source) setMessage(source);
}

/** Redraws the initial-orbit preview soon (coalescing keystrokes); only while its tab is shown. */
function schedulePreview() {
  state.previewDirty = true;
  if ($("panel-preview").hidden || !state.form) return;
  const plot = $("preview-plot");
  const seq = (state.previewSeq = (state.previewSeq || 0) + 1);
  plot.dataset.pending = "true";  // cleared when the latest edit is drawn (tests wait on it)
  clearTimeout(state.previewTimer);
  state.previewTimer = setTimeout(async () => {
    state.previewDirty = false;
    try {
      await drawPreview(plot, $("preview-facts"), $("preview-message"), state.form.get());
    } catch (err) {
      $("preview-message").textContent = `No preview: ${err.message}`;
    }
    if (seq === state.previewSeq) plot.dataset.pending = "false";
  }, 120);
}

/** What the editor started from ({label, spec as the form holds it}): run names are derived from it. */
function setBase(label) {
  state.base = { label, spec: state.form.get() };
  try { localStorage.setItem(BASE_KEY, JSON.stringify(state.base)); } catch { /* storage off */ }
}

/** The name the current spec runs under: the user's own, or derived from the base and the edits. */
function runName(spec) {
  const typed = state.nameEdited && spec.name;
  return typed ? spec.name : deriveName(state.base, spec);
}

/** Keeps the name field showing the derived name while the user has not typed one. */
function syncName() {
  const f = state.form?.field("name");
  if (!f?.input || state.nameEdited) return;
  const name = deriveName(state.base, state.form.get());
  if (f.input.value !== name) f.input.value = name;
  f.input.title = `${name} (derived from ${state.base?.label || "the spec"} and your edits; type to name the run yourself)`;
  f.input.placeholder = "derived from the preset and your edits";
}

/** After every render of the form: the search/advanced filter, and noting when the user types a name. */
function afterRender() {
  state.tools?.rendered();
  const input = state.form.field("name")?.input;
  input?.addEventListener("input", () => { state.nameEdited = input.value.trim() !== ""; if (!state.nameEdited) syncName(); });
}

function formChanged() { syncName(); saveDraft(); schedulePreview(); scheduleCheck(); }

function saveDraft() {
  try { localStorage.setItem(DRAFT_KEY, JSON.stringify(state.form.get())); } catch { /* storage full or off */ }
}

function savedSpecs() { try { return JSON.parse(localStorage.getItem(SAVED_KEY) || "{}"); } catch { return {}; } }

function refreshSaved() {
  const sel = $("saved-select");
  const names = Object.keys(savedSpecs()).sort();
  sel.replaceChildren(el("option", { value: "", text: names.length ? "saved…" : "nothing saved" }), ...names.map((n) => el("option", { value: n, text: n })));
}

function download(name, text, type = "application/json") {
  const a = el("a", { href: URL.createObjectURL(new Blob([text], { type })), download: name });
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// --- presets ------------------------------------------------------------------------------

function fillPresets() {
  const sel = $("preset-select");
  const byKind = new Map();
  for (const p of state.presets) { if (!byKind.has(p.kind)) byKind.set(p.kind, []); byKind.get(p.kind).push(p); }
  for (const [kind, list] of byKind) {
    sel.append(el("optgroup", { label: kind }, list.map((p) => el("option", { value: p.name, title: [p.title, p.source, runTimeText(p)].filter(Boolean).join(" — "), text: presetLabel(p) }))));
  }
}

/** "≈ 12 s" / "≈ 3.5 min": the preset's measured compute time (GET /api/presets expected_run_s), or "" when not measured. */
function runTimeText(p) {
  const s = p.expected_run_s;
  if (typeof s !== "number") return "";
  return s < 1 ? "< 1 s" : s < 90 ? `≈ ${fmt(s, 2)} s` : `≈ ${fmt(s / 60, 2)} min`;
}

/** A preset's short, complete name in the picker ("Thesis Fig 5.22 50 days · 50 d"); the long title is shown below it. */
function presetLabel(p) {
  let name = p.spec?.name || p.title || p.name;
  if (!p.spec?.name && name.length > 44 && name.indexOf(",") > 12) name = name.slice(0, name.indexOf(","));  // the rest is shown below the picker
  if (/\b(year|period)\b/i.test(name)) return name;
  const d = typeof p.spec?.duration_days === "number" ? `${fmt(p.spec.duration_days, 4)} d`
    : typeof p.spec?.duration_s === "number" ? `${fmt(p.spec.duration_s / 86400, 4)} d` : "";
  return d && !/\d\s*(d|days?|year)\b/i.test(name) ? `${name} · ${d}` : name;
}

function pickPreset(name) {
  const p = state.presets.find((x) => x.name === name);
  const meta = $("preset-meta");
  meta.replaceChildren();
  if (p) {
    meta.append(el("strong", { class: "preset-title", text: p.title || p.name }), document.createTextNode(" "),
      el("span", { text: [p.source, p.notes, p.expected_run_s != null ? `runs in ${runTimeText(p)} (${p.run_time_note})` : ""].filter(Boolean).join(" — ") }));
    meta.title = p.name;
    loadSpec(p.spec, { source: `Loaded preset ${p.name}.`, label: p.spec?.name || p.title || p.name });
  }
}

// --- running ------------------------------------------------------------------------------

async function run() {
  if (state.submitting) return;  // a double click or Ctrl+Enter twice: one job
  clearTimeout(state.checkTimer);             // a pending or answering dry run must not redraw the fields after this
  state.checkSeq = (state.checkSeq || 0) + 1;
  const form = state.form;
  const errors = form.validate();
  if (errors.length) {
    errors[0].field?.focus();
    setMessage(`Not submitted: ${errors.length} field${errors.length > 1 ? "s" : ""} out of range or missing (${errors[0].path}: ${errors[0].msg}).`, true);
    return;
  }
  const spec = form.get();
  spec.name = runName(spec);
  const key = JSON.stringify(spec);
  const last = state.lastSubmit;
  if (last && last.key === key && performance.now() - last.t < 1500) {  // the same spec again at once: a doubled key press
    setMessage(`Already submitted as job ${last.id} a moment ago; press Run again to start another job with this spec.`);
    state.lastSubmit = null;
    return;
  }
  state.submitting = true;
  $("run-button").disabled = true;
  $("run-button").textContent = "Submitting…";
  setMessage("Submitting…");
  try {
    // one Idempotency-Key per press of Run: a retry after a lost answer returns the job the first request made
    const idemKey = crypto.randomUUID ? crypto.randomUUID() : `${Date.now()}-${Math.random().toString(36).slice(2)}`;
    const accepted = await api.submit(spec, idemKey).catch((err) => {
      if (err instanceof ApiError && err.status === 0) return api.submit(spec, idemKey);
      throw err;
    });
    jobIds.add(accepted.id);
    state.lastSubmit = { key, t: performance.now(), id: accepted.id };
    setMessage(`Job ${accepted.id} queued.`);
    follow(accepted.id, spec.name, spec);
    refreshJobs();
  } catch (err) {
    if (err instanceof ApiError && err.fieldErrors.length) {
      const { placed, unplaced } = form.showServerErrors(err.fieldErrors);
      setMessage(`The service refused the spec: ${[...placed, ...unplaced].map((e) => `${e.path}: ${e.msg}`).join("; ")}`, true);
    } else {
      setMessage(`Could not submit: ${err.message}`, true);
    }
  } finally {
    state.submitting = false;
    $("run-button").disabled = false;
    $("run-button").textContent = "Run";
  }
}

function follow(id, label, spec = null) {
  state.watcher?.stop?.();
  state.live?.stop();
  state.current = id;
  state.liveText = "";
  $("cancel-button").disabled = false;
  setProgress(0, "queued");
  state.progressShown = 0;
  const watcher = watchJob(id, (s) => {
    if (state.current !== id) return;
    if (typeof s.progress === "number") setProgress(ACTIVE.has(s.status) ? Math.max(s.progress, state.progressShown || 0) : s.progress, s.status);
    if (s.status) setMessage(`${label}: ${s.status}${state.liveText && ACTIVE.has(s.status) ? ` — ${state.liveText}` : s.message ? ` — ${s.message}` : ""}`);
  });
  state.watcher = watcher;
  // the run's histories grow in the results panel while it runs (the finished result replaces them)
  state.shown = id;
  showResultHead(id, { id, status: "running", name: label, kind: spec?.kind });
  purgePlots($("result-body"));
  delete $("result-body").dataset.rendered;  // set again when this job's result is drawn
  $("result-body").replaceChildren(el("p", { class: "empty", text: "Waiting for the first samples of the run…" }));
  if ($("panel-preview").hidden === false) selectTab("tab-results");
  state.live = watchLive($("result-body"), id, {
    spanS: spanSeconds(spec),
    onReport: (live) => {
      if (state.current !== id || !ACTIVE.has(live.status)) return;
      state.liveText = liveText(live);
      setProgress(Math.max(live.progress || 0, state.progressShown || 0), live.status);  // two sources: never backwards
      setMessage(`${label}: ${live.status} — ${state.liveText}`);
    },
  });
  watcher.then(async (final) => {
    state.live?.stop();
    if (state.current !== id) return;
    $("cancel-button").disabled = true;
    refreshJobs();
    if (final.status === "succeeded") {
      setProgress(1, "succeeded");
      setMessage(`${label}: succeeded${final.message ? ` — ${final.message}` : ""}.`);
      openResult(id, final);
    } else {
      setProgress(final.progress ?? 0, final.status);
      setMessage(`${label}: ${final.status}${final.error?.msg ? ` — ${final.error.msg}` : ""}`, final.status === "failed");
      showResultHead(id, final);
      if (final.status === "failed") showError($("result-body"), "The job failed.", final.error || {});
      else $("result-body").replaceChildren(el("p", { class: "empty", text: `Job ${final.status}.` }));
      selectTab("tab-results");
    }
  });
}

/** The simulated span of a spec [s] (lunar kinds: duration_days; formation: duration_s). */
function spanSeconds(spec) {
  if (typeof spec?.duration_days === "number") return spec.duration_days * 86400;
  if (typeof spec?.duration_s === "number") return spec.duration_s;
  return 0;
}

/** "computing: arc 12 of ≈ 40 · 3.2 s so far · ETA ≈ 9 s" from an answer of the partial route. */
function liveText(live) {
  const parts = [live.text || live.status];
  if (typeof live.computing_s === "number") parts.push(`${fmt(live.computing_s, 2)} s computing so far`);
  if (typeof live.eta_s === "number") parts.push(`ETA ≈ ${fmt(Math.max(1, live.eta_s), 2)} s`);
  return parts.join(" · ");
}

// Check: the schema's ranges and the cross-field rules in the browser first (instant, at the field), then
// the service's dry run (POST /api/jobs/validate), which applies everything a submission would.
const COST_BUDGET = 1e6;  // ORBITDECK_COST_BUDGET default, day·degree²
const MOON_RADIUS_KM = 1737.4;

/** Cross-field rules checked in the browser: [{path, msg, field}]. */
function crossFieldErrors(spec) {
  const out = [];
  const add = (path, msg) => { const field = state.form.field(path); field?.showError(msg); out.push({ path, msg, field }); };
  const g = spec.gravity;
  if (g && Number.isInteger(g.degree) && Number.isInteger(g.order) && g.order > g.degree) add("gravity.order", `order ${g.order} > degree ${g.degree}; allowed order ≤ degree`);
  if (g && Number.isInteger(g.degree) && typeof spec.duration_days === "number" && spec.kind !== "formation") {
    const cost = spec.duration_days * g.degree ** 2 * (spec.kind === "control" ? 10 : 1);
    if (cost > COST_BUDGET) add("duration_days", `cost ${fmt(cost, 4)} day·degree² > the default budget ${fmt(COST_BUDGET)} day·degree² (duration × degree²${spec.kind === "control" ? " × 10 for control" : ""}); shorten the run or lower the degree`);
  }
  const el_ = spec.initial?.elements;
  if (spec.kind !== "formation" && el_ && typeof el_.a_km === "number" && typeof el_.e === "number" && el_.e < 1) {
    const rp = el_.a_km * (1 - el_.e);
    if (rp <= MOON_RADIUS_KM) add("initial.elements", `periapsis radius a(1−e) = ${fmt(rp, 6)} km is at or below the lunar surface; allowed > ${MOON_RADIUS_KM} km`);
  }
  const year = typeof spec.epoch === "string" ? Number(spec.epoch.slice(0, 4)) : NaN;
  if (Number.isFinite(year) && (year < 1900 || year > 2049)) add("epoch", `year ${year} outside the DE421 span; allowed 1900..2049`);
  return out;
}

/**
 * Check: the schema's ranges in the browser (instant, at the field), then the service's dry run
 * (POST /api/jobs/validate: everything a submission checks — the gravity file's degree, the
 * ephemeris span, the cost guard, the physical rules), whose refusals are shown at their fields.
 * The browser's own cross-field rules stand in only when the service cannot be asked.
 * ``quiet``: the debounced check while editing (no focus moves, no message unless refused).
 */
async function check({ quiet = false } = {}) {
  // the quiet check leaves the browser's own messages alone (validate() redraws every field's): the service names any problem
  const errors = quiet ? [] : state.form.validate();
  if (errors.length) {
    if (!quiet) {
      errors[0].field?.focus();
      setMessage(`${errors.length} field${errors.length > 1 ? "s need" : " needs"} attention (${errors[0].path}: ${errors[0].msg}).`, true);
    }
    return;
  }
  const spec = state.form.get();
  const seq = (state.checkSeq = (state.checkSeq || 0) + 1);
  if (!quiet) setMessage("Checking with the service…");
  $("validate-button").dataset.state = "checking";
  try {
    await api.validate(spec);
    if (seq !== state.checkSeq) return;
    state.form.clearErrors();
    if (!quiet || state.refusedByCheck) setMessage("The service accepts this spec: every field within its allowed range, the gravity file's degree, the ephemeris span and the cost limit checked (nothing was run).");
    state.refusedByCheck = false;
    $("validate-button").dataset.state = "accepted";
  } catch (err) {
    if (seq !== state.checkSeq) return;
    if (err instanceof ApiError && err.fieldErrors.length) {
      const { placed, unplaced } = state.form.showServerErrors(err.fieldErrors, { focus: !quiet });
      setMessage(`The service would refuse it: ${[...placed, ...unplaced].map((e) => `${e.path}: ${e.msg}`).join("; ")}`, true);
      state.refusedByCheck = true;
      $("validate-button").dataset.state = "refused";
    } else {
      const cross = crossFieldErrors(spec);  // the service is unreachable: the rules the browser knows
      if (cross.length) state.form.showGeneral(`${cross.length} rule${cross.length > 1 ? "s" : ""} broken:`, cross);
      if (!quiet || cross.length) setMessage(`Could not check with the service (${err.message})${cross.length ? `; in the browser: ${cross.map((e) => `${e.path}: ${e.msg}`).join("; ")}` : ""}.`, true);
      $("validate-button").dataset.state = "unreachable";
    }
  }
}

/** The dry run again shortly after the last edit (debounced), so a refusal shows while editing. */
function scheduleCheck() {
  clearTimeout(state.checkTimer);
  state.checkTimer = setTimeout(() => check({ quiet: true }), CHECK_DEBOUNCE_MS);
}

async function cancel() {
  if (!state.current) return;
  try { await api.cancel(state.current); setMessage(`Cancel requested for ${state.current}.`); } catch (err) { setMessage(`Cancel failed: ${err.message}`, true); }
}

// --- results ------------------------------------------------------------------------------

function showResultHead(id, status) {
  $("result-head").hidden = false;
  $("result-title").textContent = jobLabel(status, id);
  const badge = $("result-status");
  $("result-partial")?.remove();
  badge.textContent = status.status;
  badge.className = `badge ${status.status}`;
  $("result-id").textContent = `job ${id.slice(0, 12)}`;
  $("result-id").title = id;
  $("share-row").hidden = true;
  $("share-button").disabled = status.status !== "succeeded";
  offerOemFor($("export-select"), status.kind);
  updateExportLink();
}

function updateExportLink() {
  const fmtSel = $("export-select").value;
  $("export-link").href = state.shown ? urls.jobExport(state.shown, fmtSel) : "#";
}

async function openResult(id, status) {
  state.shown = id;
  location.hash = `job=${id}`;
  if (!status) { try { status = await api.job(id); } catch (err) { showError($("result-body"), `Job ${id} is not available.`, err); return; } }
  showResultHead(id, status);
  selectTab("tab-results");
  if (status.status !== "succeeded") {
    $("result-body").replaceChildren(el("p", { class: "empty", text: `Job ${id} is ${status.status}; its result appears here when it succeeds.` }));
    return;
  }
  state.pendingScene = urls.jobScene(id);
  if (!$("panel-3d").hidden) mountScene();
  else clearScene($("viewer"), "Open this tab to load the 3-D scene of the shown result.");
  try {
    const { result } = await loadResult($("result-body"), () => api.result(id, PLOT_POINTS), { status });
    state.resultCache.set(id, result);
    if (result.status && result.status !== "succeeded" && state.shown === id) {  // finished early (impact, empty tank): a partial result
      $("result-status").after(el("span", { class: "badge partial", id: "result-partial", text: `partial: ${result.status}` }));
    }
  } catch (err) {
    showError($("result-body"), `Could not load the result of ${id}.`, err);
  }
}

function mountScene() {
  const viewer = $("viewer");
  if (!state.pendingScene) return;
  const existing = viewer.querySelector("iframe");
  if (existing && existing.dataset.sceneUrl === state.pendingScene) return;
  const id = state.shown;
  showScene(viewer, state.pendingScene, { timeline: () => state.resultCache.get(id) });
}

async function share() {
  if (!state.shown) return;
  try {
    const s = await api.share(state.shown);
    const full = new URL(s.url, location.origin).href;
    const input = $("share-url");
    input.value = full; $("share-row").hidden = false; $("open-share").href = s.url;
    input.focus(); input.select();
    setMessage(`Share link created: ${full}`);
  } catch (err) { setMessage(`Could not create a share link: ${err.message}`, true); }
}

// --- jobs list ------------------------------------------------------------------------------

async function refreshJobs() {
  const ids = jobIds.all();
  $("jobs-count").textContent = ids.length ? `(${ids.length})` : "";
  let statuses = [];
  try { statuses = await api.jobs(ids); } catch { /* service down: keep the old table */ }
  for (const s of statuses) state.statuses.set(s.id, s);
  renderJobs(ids);
  renderCompareJobs(ids);
  clearTimeout(state.pollTimer);
  if (statuses.some((s) => ACTIVE.has(s.status))) state.pollTimer = setTimeout(refreshJobs, 2000);
}

function jobLabel(s, id) { return s?.name || s?.spec?.name || (s?.spec ? fallbackName(s.spec, id) : `${s?.kind || "job"} ${id.slice(0, 8)}`); }

function renderJobs(ids) {
  const container = $("jobs-table");
  if (!ids.length) { container.replaceChildren(el("p", { class: "empty", text: "No jobs from this browser yet." })); return; }
  const rows = ids.map((id) => {
    const s = state.statuses.get(id);
    const status = s?.status || "unknown";
    const times = s ? runTimes(s) : {};
    const secs = times.run_s ?? null;
    return el("tr", { class: id === state.shown ? "selected" : "" },
      el("td", {}, el("button", { type: "button", class: "link", text: jobLabel(s, id), onclick: () => openResult(id) })),
      el("td", { text: s?.kind || "—" }),
      el("td", {}, el("span", { class: `badge ${status}`, text: status })),
      el("td", { class: "num", text: s ? `${fmt(100 * (s.progress || 0), 3)} %` : "—" }),
      el("td", { text: when(s?.created_at) }),
      el("td", { class: "num", text: secs === null ? "—" : `${fmt(secs, 4)} s`,
        title: s ? `run ${fmt(secs, 4)} s, queue wait ${fmt(times.queue_s, 3)} s, total ${fmt(times.total_s, 4)} s (${RUN_TIME_NOTE})` : "" }),
      el("td", { class: "num", text: id.slice(0, 12), title: id }),
      el("td", { class: "actions" },
        s && ACTIVE.has(status) ? el("button", { type: "button", class: "small danger", text: "Cancel", onclick: async () => { await api.cancel(id).catch(() => {}); refreshJobs(); } }) : null,
        el("button", { type: "button", class: "small", text: "Edit spec", disabled: !s?.spec, onclick: () => s?.spec && loadSpec(s.spec, { source: `Spec of job ${id} loaded into the editor.`, label: jobLabel(s, id) }) }),
        el("button", { type: "button", class: "small", text: "Remove", title: "Forget this job in this browser", onclick: () => { jobIds.remove(id); refreshJobs(); } })));
  });
  container.replaceChildren(el("table", { class: "data-table", id: "jobs-list" },
    el("thead", {}, el("tr", {}, ["job", "kind", "status", "progress", "created", "run time", "id", ""].map((h) => el("th", { scope: "col", text: h })))),
    el("tbody", {}, rows)));
}

// --- compare and sweeps -------------------------------------------------------------------

function renderCompareJobs(ids) {
  const done = ids.filter((id) => state.statuses.get(id)?.status === "succeeded");
  const container = $("compare-jobs");
  if (!done.length) { container.replaceChildren(el("p", { class: "empty", text: "Finished jobs of this browser can be overlaid here." })); return; }
  const labels = distinctLabels(done.map((id) => ({ id, label: jobLabel(state.statuses.get(id), id) })));
  container.replaceChildren(el("table", { class: "data-table" },
    el("thead", {}, el("tr", {}, ["overlay", "job", "kind", "id"].map((h) => el("th", { scope: "col", text: h })))),
    el("tbody", {}, done.map((id, k) => {
      const s = state.statuses.get(id);
      const label = labels[k];
      const box = el("input", { type: "checkbox", "aria-label": `overlay ${label}`, "data-job": id });
      box.checked = state.compareSelection.has(id);
      box.addEventListener("change", () => { if (box.checked) state.compareSelection.add(id); else state.compareSelection.delete(id); });
      return el("tr", {}, el("td", {}, box), el("td", { text: label }), el("td", { text: s.kind }), el("td", { class: "num", text: id.slice(0, 12), title: id }));
    }))));
}

async function cachedResult(id) {
  if (!state.resultCache.has(`${id}:c`)) state.resultCache.set(`${id}:c`, await api.result(id, COMPARE_POINTS));
  return state.resultCache.get(`${id}:c`);
}

async function compare() {
  const msg = $("compare-message");
  const sweepId = $("compare-sweep").value;
  let entries = [];
  let paramLabel = "parameter";
  try {
    if (sweepId) {
      const sweep = await api.sweep(sweepId);
      const ids = sweep.job_ids || [];
      msg.textContent = `Sweep ${sweepId}: ${sweep.status}, ${ids.length} jobs.`;
      const statuses = await api.jobs(ids);
      const ok = new Set(statuses.filter((s) => s.status === "succeeded").map((s) => s.id));
      for (let k = 0; k < ids.length; k++) {
        if (!ok.has(ids[k])) continue;
        const params = sweep.parameters?.[k] || {};
        const [path, value] = Object.entries(params)[0] || ["", null];
        paramLabel = sweepParamLabel(path) || paramLabel;
        entries.push({ label: path ? `${path.split(".").pop()} = ${fmt(value, 6)}` : ids[k], result: await cachedResult(ids[k]), param: typeof value === "number" ? value : undefined });
      }
    } else {
      const ids = [...state.compareSelection];
      const refusal = mixedKinds(ids.map((id) => ({ id, kind: state.statuses.get(id)?.kind, label: jobLabel(state.statuses.get(id), id) })));
      if (refusal) { msg.textContent = refusal; msg.classList.add("error"); $("compare-card").hidden = true; return; }
      const labels = overlayLabels(ids.map((id) => ({ id, label: jobLabel(state.statuses.get(id), id), spec: state.statuses.get(id)?.spec })));
      for (let k = 0; k < ids.length; k++) entries.push({ label: labels[k], result: await cachedResult(ids[k]) });
    }
  } catch (err) { msg.textContent = `Could not load: ${err.message}`; return; }
  msg.classList.remove("error");
  if (!entries.length) { msg.textContent = sweepId ? "No finished jobs in this sweep yet." : "Tick at least one finished job (or choose a sweep)."; return; }
  const qs = availableQuantities(entries.map((e) => e.result));
  const qSel = $("compare-quantity");
  const wanted = state.preferQuantity || qSel.value;
  state.preferQuantity = null;
  qSel.replaceChildren(...qs.map((q) => el("option", { value: q.key, text: q.label })));
  qSel.value = qs.some((q) => q.key === wanted) ? wanted : qs[0]?.key;
  if (!qSel.value) { msg.textContent = "These results have no common history to overlay."; return; }
  $("compare-card").hidden = false;
  $("compare-title").textContent = `${QUANTITIES[qSel.value].label} — ${entries.length} job${entries.length > 1 ? "s" : ""}${sweepId ? ` of sweep ${sweepId.slice(0, 12)}; right: ${scalarLabel($("compare-scalar").value)} vs ${paramLabel}` : ""}`;
  await drawCompare($("compare-plot"), entries, qSel.value, { paramLabel, scalar: $("compare-scalar").value });
  $("compare-table").replaceChildren(scalarTable(entries));
  const without = entries.filter((e) => !Array.isArray(QUANTITIES[qSel.value].get(e.result)));
  const drawn = entries.length - without.length;
  msg.textContent = `${drawn} job${drawn !== 1 ? "s" : ""} overlaid.` + (without.length ? ` Not drawn (no ${QUANTITIES[qSel.value].label} in their results): ${without.map((e) => e.label).join("; ")}.` : "");
}

/** The families whose histories can share an axis: lunar orbits (propagate, control) and formations (relative motion). */
const FAMILY = { propagate: "lunar orbit", control: "lunar orbit", formation: "formation" };

/** A message refusing an overlay that mixes families, or null. */
function mixedKinds(items) {
  const groups = new Map();
  for (const it of items) { const f = FAMILY[it.kind] || it.kind || "unknown"; if (!groups.has(f)) groups.set(f, []); groups.get(f).push(it.label); }
  if (groups.size < 2) return null;
  const parts = [...groups].map(([f, labels]) => `${labels.length} ${f} job${labels.length > 1 ? "s" : ""} (${labels.join("; ")})`);
  return `Not overlaid: ${parts.join(" and ")} share no history (a formation's relative motion in m against a lunar orbit's elements). Tick jobs of one kind.`;
}

/** "controller.weights.w3 [–]": a swept path with its unit, as the sweep picker names it. */
function sweepParamLabel(path) {
  if (!path) return "";
  const option = [...$("sweep-path").options].find((o) => o.value === path);
  return option ? option.textContent : path;
}

function refreshSweepPaths() {
  const sel = $("sweep-path");
  const old = sel.value;
  sel.replaceChildren(...state.form.numericPaths().map((p) => el("option", { value: p.path, text: p.label })));
  const preferred = ["controller.weights.w3", "controller.w3", "weights.w3"].find((p) => [...sel.options].some((o) => o.value === p));
  sel.value = [...sel.options].some((o) => o.value === old) ? old : preferred || sel.options[0]?.value || "";
}

async function refreshSweeps() {
  const sel = $("compare-sweep");
  const old = sel.value;
  sel.replaceChildren(el("option", { value: "", text: "— selected jobs —" }), ...sweepIds.all().map((id) => el("option", { value: id, text: `sweep ${id.slice(0, 12)}` })));
  sel.value = old;
}

async function runSweep() {
  const hint = $("sweep-hint");
  const path = $("sweep-path").value;
  const values = $("sweep-values").value.split(/[,;\s]+/).filter(Boolean).map(Number);
  if (!path || !values.length || values.some((v) => !Number.isFinite(v))) { hint.textContent = "Give a parameter and a comma-separated list of numbers."; hint.classList.add("error"); return; }
  const errors = state.form.validate();
  if (errors.length) { hint.textContent = `Fix the scenario first: ${errors[0].path}: ${errors[0].msg}`; hint.classList.add("error"); return; }
  hint.classList.remove("error");
  delete $("compare-plot").dataset.rendered;  // set again when this sweep's overlay is drawn
  const base = state.form.get();
  if (base.kind === "control") {  // a controller study: overlay the thrust, and its mean and peak against the parameter
    state.preferQuantity = "thrust_N";  // applied when the sweep's results arrive (the quantity list follows the results)
    $("compare-scalar").value = "thrust_mean_max_N";
  }
  try {
    const s = await api.submitSweep({ base, path, values });
    sweepIds.add(s.id);
    for (const id of s.job_ids || []) jobIds.add(id);
    await refreshSweeps();
    $("compare-sweep").value = s.id;
    refreshJobs();
    const poll = async () => {
      const st = await api.sweep(s.id).catch(() => null);
      if (!st) return;
      hint.textContent = `Sweep ${s.id}: ${st.status}, ${fmt(100 * (st.progress || 0), 3)} % of ${s.job_ids.length} jobs.`;
      if (ACTIVE.has(st.status)) setTimeout(poll, 1500);
      else { refreshJobs(); compare(); }
    };
    poll();
  } catch (err) {
    if (err instanceof ApiError && err.fieldErrors.length) {
      hint.textContent = `Refused: ${err.fieldErrors.map((e) => `${e.loc}: ${e.msg}`).join("; ")}`;
    } else hint.textContent = `Could not start the sweep: ${err.message}`;
    hint.classList.add("error");
  }
}

// --- tabs ---------------------------------------------------------------------------------

function selectTab(id) {
  for (const tab of document.querySelectorAll("[role=tab]")) {
    const on = tab.id === id;
    tab.setAttribute("aria-selected", String(on));
    tab.tabIndex = on ? 0 : -1;
    $(tab.getAttribute("aria-controls")).hidden = !on;
  }
  if (id === "tab-3d") mountScene();
  if (id === "tab-preview" && state.previewDirty) schedulePreview();
  if (id === "tab-jobs") refreshJobs();
}

function wireTabs() {
  const tabs = [...document.querySelectorAll("[role=tab]")];
  for (const tab of tabs) {
    tab.addEventListener("click", () => selectTab(tab.id));
    tab.addEventListener("keydown", (ev) => {
      const k = tabs.indexOf(tab);
      let next = null;
      if (ev.key === "ArrowRight") next = tabs[(k + 1) % tabs.length];
      if (ev.key === "ArrowLeft") next = tabs[(k - 1 + tabs.length) % tabs.length];
      if (ev.key === "Home") next = tabs[0];
      if (ev.key === "End") next = tabs[tabs.length - 1];
      if (next) { ev.preventDefault(); selectTab(next.id); next.focus(); }
    });
  }
}

// --- start --------------------------------------------------------------------------------

function wire() {
  $("preset-select").addEventListener("change", (ev) => pickPreset(ev.target.value));
  $("kind-select").addEventListener("change", (ev) => {
    const kind = ev.target.value;
    const old = state.form.get();
    const props = state.form.kinds.get(kind).properties || {};
    const carried = Object.fromEntries(Object.entries(old).filter(([k]) => k in props && k !== "kind"));
    state.form.render(kind, carried);
    afterRender();
    setBase(fallbackName(state.form.get()));
    refreshSweepPaths();
    formChanged();
  });
  $("run-button").addEventListener("click", run);
  $("validate-button").addEventListener("click", check);
  $("cancel-button").addEventListener("click", cancel);
  $("share-button").addEventListener("click", share);
  $("copy-share").addEventListener("click", async () => {
    const input = $("share-url");
    try { await navigator.clipboard.writeText(input.value); setMessage("Share link copied."); } catch { input.select(); document.execCommand?.("copy"); }
  });
  $("export-select").addEventListener("change", updateExportLink);
  $("refresh-jobs").addEventListener("click", refreshJobs);
  $("compare-button").addEventListener("click", compare);
  $("compare-quantity").addEventListener("change", compare);
  $("compare-scalar").addEventListener("change", () => { if ($("compare-sweep").value) compare(); });
  $("sweep-run").addEventListener("click", runSweep);
  $("save-spec").addEventListener("click", () => {
    const spec = state.form.get();
    const name = $("save-name").value.trim() || spec.name || `${spec.kind} ${new Date().toISOString().slice(0, 16)}`;
    const saved = savedSpecs(); saved[name] = spec;
    localStorage.setItem(SAVED_KEY, JSON.stringify(saved));
    refreshSaved(); $("saved-select").value = name;
    setMessage(`Saved "${name}" in this browser.`);
  });
  $("load-spec").addEventListener("click", () => {
    const name = $("saved-select").value;
    const spec = savedSpecs()[name];
    if (spec) loadSpec(spec, { source: `Loaded saved spec "${name}".` });
  });
  $("delete-spec").addEventListener("click", () => {
    const name = $("saved-select").value; if (!name) return;
    const saved = savedSpecs(); delete saved[name];
    localStorage.setItem(SAVED_KEY, JSON.stringify(saved)); refreshSaved(); setMessage(`Deleted "${name}".`);
  });
  $("download-spec").addEventListener("click", () => {
    const spec = state.form.get();
    download(`${(spec.name || $("preset-select").value || spec.kind).replace(/[^\w.-]+/g, "_")}.json`, JSON.stringify(spec, null, 2));
  });
  $("upload-spec").addEventListener("change", async (ev) => {
    const file = ev.target.files[0]; if (!file) return;
    try { loadSpec(JSON.parse(await file.text()), { source: `Loaded ${file.name}.` }); }
    catch (err) { setMessage(`${file.name} is not a JSON spec: ${err.message}`, true); }
    ev.target.value = "";
  });
  document.addEventListener("keydown", (ev) => {
    if ((ev.ctrlKey || ev.metaKey) && ev.key === "Enter") { ev.preventDefault(); run(); }
  });
  $("spec-form").addEventListener("submit", (ev) => { ev.preventDefault(); run(); });
  // a #job=… link pasted into this open tab opens that job (the address bar changes only the hash)
  window.addEventListener("hashchange", () => {
    const m = location.hash.match(/job=([\w-]+)/);
    if (m && m[1] !== state.shown && state.form) openResult(m[1]);
  });
  wireTabs();
}

async function start() {
  wire();
  warmUpPlotly();
  api.health().then((h) => {
    const s = $("service-status"); s.classList.add("ok"); s.querySelector("span").textContent = `service ${h.version || "ok"}`;
  }).catch(() => { const s = $("service-status"); s.classList.add("down"); s.querySelector("span").textContent = "service unreachable"; });
  let schema;
  try {
    [schema, state.presets, state.thrusters] = await Promise.all([api.schema(), api.presets().catch(() => []), api.thrusters().catch(() => [])]);
  } catch (err) {
    $("spec-form").replaceChildren(el("div", { class: "error-box", text: `Could not load the job schema: ${err.message}` }));
    return;
  }
  // the thruster is picked from the catalog (a plain text field if the catalog could not be loaded)
  const picker = thrusterChoices(state.thrusters || []);
  state.form = new SpecForm($("spec-form"), schema, {
    onChange: formChanged,
    choices: state.thrusters?.length ? { "propulsion.thruster": picker } : {},
    couple: (form) => couplePropulsion(form, picker.byName),
  });
  state.tools = new FormTools(state.form, { container: $("spec-form"), search: $("field-search"), toggle: $("advanced-toggle"), note: $("field-search-note") });
  $("kind-select").replaceChildren(...[...state.form.kinds.keys()].map((k) => el("option", { value: k, text: k })));
  fillPresets();
  attachPresetSearch($("preset-select"), state.presets);
  $("compare-quantity").replaceChildren(...Object.entries(QUANTITIES).map(([k, q]) => el("option", { value: k, text: q.label })));
  $("compare-scalar").replaceChildren(...Object.entries(SCALARS).map(([k, q]) => el("option", { value: k, text: q.label })),
    ...Object.entries(SCALAR_GROUPS).map(([k, q]) => el("option", { value: k, text: q.label })));
  refreshSaved();
  refreshSweeps();

  let fork = null, draft = null;
  try { fork = JSON.parse(localStorage.getItem(FORK_KEY) || "null"); } catch { /* none */ }
  try { draft = JSON.parse(localStorage.getItem(DRAFT_KEY) || "null"); } catch { /* none */ }
  if (fork && new URLSearchParams(location.search).has("fork")) {
    localStorage.removeItem(FORK_KEY);
    loadSpec(fork.spec, { source: `Forked from shared result ${fork.from}: edit and press Run.`, label: fork.spec?.name || fallbackName(fork.spec) });
    history.replaceState(null, "", "/");
  } else if (draft && draft.kind) {
    let base = null;
    try { base = JSON.parse(localStorage.getItem(BASE_KEY) || "null"); } catch { /* none */ }
    loadSpec(draft, { source: "Restored the spec you were editing." });
    if (base?.spec?.kind === draft.kind) state.base = base; else setBase(draft.name || fallbackName(draft));
    syncName();
  } else {
    const first = state.presets.find((p) => p.name === START_PRESET) || state.presets.find((p) => p.kind === "propagate") || state.presets[0];
    if (first) { $("preset-select").value = first.name; pickPreset(first.name); }
    else loadSpec({ kind: [...state.form.kinds.keys()][0] });
  }
  setProgress(0, "");
  await refreshJobs();
  const m = location.hash.match(/job=([\w-]+)/);
  const ids = jobIds.all();
  if (m) openResult(m[1]);
  else selectTab("tab-preview");  // nothing to show yet: the orbit being edited
  const active = ids.find((id) => ACTIVE.has(state.statuses.get(id)?.status));
  if (active) follow(active, jobLabel(state.statuses.get(active), active), state.statuses.get(active)?.spec);
  window.orbitdeck = Object.assign(window.orbitdeck || {}, { currentSpec: () => state.form.get(), openJob: (id) => openResult(id) });
  document.body.dataset.ready = "true";
}

start();
