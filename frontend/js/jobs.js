// This browser's jobs: their ids live in localStorage; statuses come from GET /api/jobs?ids=...
// and a running job's progress from its Server-Sent Events (GET /api/jobs/{id}/events).

import { api, urls } from "./api.js";

const KEY = "orbitdeck.jobs";
const SWEEP_KEY = "orbitdeck.sweeps";
export const ACTIVE = new Set(["queued", "running"]);

function load(key) {
  try { return JSON.parse(localStorage.getItem(key) || "[]"); } catch { return []; }
}

export const jobIds = {
  all: () => load(KEY),
  add(id) { const ids = load(KEY).filter((x) => x !== id); ids.unshift(id); localStorage.setItem(KEY, JSON.stringify(ids.slice(0, 200))); },
  remove(id) { localStorage.setItem(KEY, JSON.stringify(load(KEY).filter((x) => x !== id))); },
};

export const sweepIds = {
  all: () => load(SWEEP_KEY),
  add(id) { const ids = load(SWEEP_KEY).filter((x) => x !== id); ids.unshift(id); localStorage.setItem(SWEEP_KEY, JSON.stringify(ids.slice(0, 50))); },
};

/**
 * Follows one job until it ends: ``onProgress({status, progress, message})`` on every event,
 * resolves with the final status. Falls back to polling if the event stream breaks.
 */
export function watchJob(id, onProgress) {
  let source = null;
  let timer = null;
  let stopped = false;
  const promise = new Promise((resolve) => {
    const finish = async (status) => {
      if (stopped) return;
      stopped = true;
      source?.close();
      clearTimeout(timer);
      let final = status;
      if (!final || !final.id) { try { final = await api.job(id); } catch { final = { id, ...(status || {}) }; } }
      onProgress(final);
      resolve(final);
    };
    const poll = async () => {
      if (stopped) return;
      try {
        const s = await api.job(id);
        onProgress(s);
        if (!ACTIVE.has(s.status)) return finish(s);
      } catch { /* keep trying */ }
      timer = setTimeout(poll, 1000);
    };
    if (typeof EventSource === "undefined") { poll(); return; }
    source = new EventSource(urls.events(id));
    source.addEventListener("progress", (ev) => { try { onProgress(JSON.parse(ev.data)); } catch { /* ignore */ } });
    source.addEventListener("done", (ev) => { let s = null; try { s = JSON.parse(ev.data); } catch { /* ignore */ } finish(s && s.id ? s : null); });
    source.onerror = () => { if (stopped) return; source.close(); source = null; poll(); };
  });
  promise.stop = () => { stopped = true; source?.close(); clearTimeout(timer); };
  return promise;
}

/** "3 min ago" style relative time for created_at (ISO string or epoch seconds). */
export function when(value) {
  if (value === null || value === undefined) return "—";
  const t = typeof value === "number" ? value * 1000 : Date.parse(value);
  if (Number.isNaN(t)) return String(value);
  const s = (Date.now() - t) / 1000;
  if (s < 60) return `${Math.max(0, Math.round(s))} s ago`;
  if (s < 3600) return `${Math.round(s / 60)} min ago`;
  if (s < 86400) return `${Math.round(s / 3600)} h ago`;
  return new Date(t).toISOString().slice(0, 16).replace("T", " ") + " UTC";
}

/**
 * A job's times [s], defined once and shown the same everywhere (result summary, jobs list, progress):
 * queue_s: created → started (waiting for a worker); run_s: started → finished (the worker loading
 * kernels, computing and writing the result; so far, while it runs); total_s: created → finished.
 * The computing part alone is the result's stats.wall_s. Null where a time is missing (a cached job never ran).
 */
export function runTimes(status) {
  const parse = (v) => (v === null || v === undefined ? NaN : typeof v === "number" ? v * 1000 : Date.parse(v));
  const created = parse(status.created_at), started = parse(status.started_at);
  const end = ACTIVE.has(status.status) ? Date.now() : parse(status.finished_at);
  const span = (a, b) => (Number.isFinite(a) && Number.isFinite(b) ? Math.max(0, (b - a) / 1000) : null);
  return { queue_s: span(created, started), run_s: span(started, end), total_s: span(created, end) };
}

/** The definitions above as a hover text. */
export const RUN_TIME_NOTE = "run time: started → finished in the worker (loading kernels, computing, writing the result); queue wait: submitted → started; total: submitted → finished";

/** Wall-clock run time of a job in seconds (started → finished), or null. */
export function runSeconds(status) {
  return runTimes(status).run_s;
}
