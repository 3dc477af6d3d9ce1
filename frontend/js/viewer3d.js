// The 3-D view: viser's own client (served from the installed viser package at /vendor/viser/)
// playing back a .viser scene recording of the result. No live Python session is needed, so
// the same view works on a shared page.
//
// viser's playback counter counts seconds of the recording (a loop of at most 240 frames of
// 0.1 s, backend/orbitdeck/api/scenes.py), not mission time; a readout above the viewer turns the
// counter into mission time in days (formation scenes label time in target orbits inside the scene);
// a colour bar gives the trail colour's scale (thrust, commanded acceleration or time).

import { urls } from "./api.js";
import { el } from "./schema_form.js";
import { fmt } from "./units.js";

const ANIMATION_FRAMES = 240;  // scenes.py: frames of a recording
const FRAME_SECONDS = 0.1;     // scenes.py: playback seconds per frame

/** Mission time [s] shown at playback second ``p`` of a recording of ``t_s`` (first and last sample kept). */
export function missionTimeAt(p, t_s) {
  const n = t_s.length;
  if (n < 2) return 0;
  const frames = Math.min(n, ANIMATION_FRAMES);
  const k = Math.max(0, Math.min(frames - 1, Math.floor(p / FRAME_SECONDS + 1e-6)));
  if (n <= ANIMATION_FRAMES) return t_s[k] - t_s[0];
  return (k / (frames - 1)) * (t_s[n - 1] - t_s[0]);  // evenly spread frames over the span
}

function timeText(t, span) {
  const d = `${fmt(t / 86400, 4)} d`;
  if (span < 2 * 86400) return `${d} (${fmt(t / 3600, 4)} h)`;
  return d;
}

/**
 * Replaces ``container``'s content with a viewer playing ``sceneUrl``; returns the iframe.
 * ``timeline()``: the shown result's {t_s} (or null while it loads), for the mission-time readout.
 */
export function showScene(container, sceneUrl, { caption = "", timeline = null } = {}) {
  const frame = el("iframe", {
    class: "viser-frame", src: urls.viewer(sceneUrl), title: "3-D scene (viser): drag to orbit, scroll to zoom, space to pause",
    loading: "eager", allow: "fullscreen", "data-scene-url": sceneUrl,
  });
  const readout = el("div", { class: "scene-time", id: "scene-time", role: "status", "aria-live": "off" },
    el("strong", { text: "Mission time " }), el("span", { class: "scene-time-value", text: "—" }),
    el("span", { class: "scene-time-note", text: "" }));
  const note = el("p", { class: "viewer-note" },
    caption || "Drag to orbit, right-drag to pan, scroll to zoom; the bar at the bottom plays the spacecraft along its path (space pauses); its counter is playback seconds of the recording, the mission time is above. ",
    el("a", { href: sceneUrl, download: "scene.viser", text: "Download the .viser recording" }), ".");
  container.replaceChildren(readout, frame, note);
  if (timeline) followPlayback(frame, readout, timeline);
  return frame;
}

// scenes.py's trail colour map (viridis stops, low to high): the colour bar below draws the same scale
const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];

const finiteMax = (a) => (a || []).reduce((m, v) => (Number.isFinite(v) && v > m ? v : m), 0);

/** What the scene's trail colour means for ``r`` (as scenes.py chooses it): {label, lo, hi, unit}. */
export function trailScale(r) {
  const t = r.t_s || [];
  const span = t.length ? t[t.length - 1] - t[0] : 0;
  const time = span >= 86400 ? { label: "mission time", lo: 0, hi: span / 86400, unit: "d" } : { label: "mission time", lo: 0, hi: span / 60, unit: "min" };
  if ("r_rel_m" in r) {
    const a = finiteMax(r.a_mag_ms2);
    return a > 0 ? { label: "|a| commanded", lo: 0, hi: a, unit: "m/s²" } : time;
  }
  const f = finiteMax(r.thrust_N);
  return f > 0 ? { label: "|F| thrust", lo: 0, hi: f, unit: "N" } : time;
}

/** A horizontal colour bar for the trail: the gradient and its ends with units. */
export function colourBar(scale) {
  const stops = VIRIDIS.map((c, k) => `rgb(${c.join(",")}) ${(100 * k) / (VIRIDIS.length - 1)}%`).join(", ");
  const mid = (scale.lo + scale.hi) / 2;
  return el("div", { class: "scene-colourbar", id: "scene-colourbar", role: "img", "aria-label": `trail colour: ${scale.label} ${fmt(scale.lo, 4)} to ${fmt(scale.hi, 4)} ${scale.unit}`,
    "data-lo": String(scale.lo), "data-hi": String(scale.hi), "data-unit": scale.unit },
  el("span", { class: "scene-colourbar-title", text: `trail colour: ${scale.label} [${scale.unit}]` }),
  el("span", { class: "scene-colourbar-scale" },
    el("i", { class: "scene-colourbar-ramp", style: `background: linear-gradient(90deg, ${stops})` }),
    el("span", { class: "scene-colourbar-ticks" }, [scale.lo, mid, scale.hi].map((v) => el("span", { text: fmt(v, 4) })))));
}

function followPlayback(frame, readout, timeline) {
  const value = readout.querySelector(".scene-time-value");
  const extra = readout.querySelector(".scene-time-note");
  let barShown = false;
  const tick = () => {
    if (!frame.isConnected) { clearInterval(timer); return; }
    const r = timeline();
    if (r?.t_s?.length && !barShown) { barShown = true; readout.after(colourBar(trailScale(r))); }
    let counter = null;
    try { counter = frame.contentDocument?.querySelector("input.mantine-NumberInput-input"); } catch { /* not loaded */ }
    if (!r?.t_s?.length || !counter) return;
    counter.title = "playback seconds of the recording (not mission time; see the readout above the viewer)";
    const p = Number(counter.value);
    if (!Number.isFinite(p)) return;
    const t_s = r.t_s;
    const span = t_s[t_s.length - 1] - t_s[0];
    const frames = Math.min(t_s.length, ANIMATION_FRAMES);
    const t = missionTimeAt(p, t_s);
    value.textContent = `t = ${timeText(t, span)} of ${timeText(span, span)}`;
    readout.dataset.missionS = String(t);
    readout.dataset.playbackS = String(p);
    extra.textContent = ` · playback ${fmt(p, 3)} s of a ${fmt(frames * FRAME_SECONDS, 3)} s loop (1 s of playback ≈ ${fmt(span / 86400 / ((frames - 1) * FRAME_SECONDS), 3)} d)`;
  };
  const timer = setInterval(tick, 100);
  tick();
}

export function clearScene(container, message) {
  container.replaceChildren(el("p", { class: "empty", text: message }));
}
