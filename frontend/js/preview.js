// Live preview of the scenario being edited: the initial osculating orbit as a two-body conic
// about the Moon, drawn in the browser (plotly scatter3d around a Moon sphere) from the editor's
// elements or Cartesian state, redrawn as fields change. No server round-trip.
//
// Frame: the selenographic axes at the epoch (thesis App. B: the inertial axes are the rotating
// axes frozen at t = 0). A rotating-frame Cartesian velocity is made inertial with ω_m × r
// (mean rotation, eq 3.14); elements are taken in the axes of the chosen frame, as the service does.

import { BASE_LAYOUT, PLOT_CONFIG } from "./plots.js";
import { fmt } from "./units.js";

/* global Plotly */

export const MU_MOON_KM3_S2 = 4902.801056;  // LP165P GM (the default gravity field)
export const MOON_RADIUS_KM = 1737.4;
export const MOON_ROTATION_RAD_S = 2.661699e-6;  // ω_m, thesis eq 3.14
const D2R = Math.PI / 180;
const ORBIT_POINTS = 361;

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.hypot(a[0], a[1], a[2]);
const scale = (a, s) => a.map((x) => x * s);
const add = (a, b) => a.map((x, k) => x + b[k]);

/** Perifocal-to-frame rotation columns P, Q, W for (Ω, i, ω) in radians (thesis App. A). */
function pqw(raan, inc, argp) {
  const [cO, sO, ci, si, cw, sw] = [Math.cos(raan), Math.sin(raan), Math.cos(inc), Math.sin(inc), Math.cos(argp), Math.sin(argp)];
  return {
    P: [cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si],
    Q: [-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si],
    W: [sO * si, -cO * si, ci],
  };
}

/** Position and velocity [km, km/s] from classical elements (angles in degrees). */
export function elementsToState({ a_km, e, i_deg, raan_deg, argp_deg, nu_deg }, mu = MU_MOON_KM3_S2) {
  const p = a_km * (1 - e * e);
  const nu = nu_deg * D2R;
  const { P, Q } = pqw(raan_deg * D2R, i_deg * D2R, argp_deg * D2R);
  const r = p / (1 + e * Math.cos(nu));
  const k = Math.sqrt(mu / p);
  return {
    r: add(scale(P, r * Math.cos(nu)), scale(Q, r * Math.sin(nu))),
    v: add(scale(P, -k * Math.sin(nu)), scale(Q, k * (e + Math.cos(nu)))),
  };
}

/** Classical elements (degrees) from a state; e ≥ 1 gives a = null (no closed orbit). */
export function stateToElements(r, v, mu = MU_MOON_KM3_S2) {
  const h = cross(r, v);
  const rn = norm(r), hn = norm(h);
  const evec = scale(add(scale(cross(v, h), 1 / mu), scale(r, -1 / rn)), 1);
  const e = norm(evec);
  const energy = dot(v, v) / 2 - mu / rn;
  const a = e < 1 ? -mu / (2 * energy) : null;
  const inc = Math.acos(Math.max(-1, Math.min(1, h[2] / hn)));
  const n = [-h[1], h[0], 0];
  const nn = norm(n);
  const angle = (u, w) => Math.acos(Math.max(-1, Math.min(1, dot(u, w) / (norm(u) * norm(w)))));
  const raan = nn > 1e-12 ? Math.atan2(n[1], n[0]) : 0;
  const refAxis = nn > 1e-12 ? n : [1, 0, 0];  // equatorial orbits: measure from +x
  let argp = e > 1e-10 ? angle(refAxis, evec) : 0;
  if (e > 1e-10 && evec[2] < 0 && nn > 1e-12) argp = 2 * Math.PI - argp;
  const fromAxis = e > 1e-10 ? evec : refAxis;
  let nu = angle(fromAxis, r);
  if (dot(r, v) < 0) nu = 2 * Math.PI - nu;
  const deg = (x) => ((x / D2R) % 360 + 360) % 360;
  return { a_km: a, e, i_deg: inc / D2R, raan_deg: deg(raan), argp_deg: deg(argp), nu_deg: deg(nu), h, energy };
}

const finite = (x) => typeof x === "number" && Number.isFinite(x);

/**
 * The initial orbit of a spec: {r, v (inertial), elements, points, frame, warnings} or {error}.
 * points: the conic sampled in true anomaly, closed (first = last) for an ellipse.
 */
export function initialOrbit(spec, mu = MU_MOON_KM3_S2) {
  const init = spec?.initial;
  if (!init) return { error: "this job kind has no lunar initial state" };
  const frame = init.frame || "inertial";
  let r, v;
  if (init.cartesian && Array.isArray(init.cartesian.r_km)) {
    r = init.cartesian.r_km; v = init.cartesian.v_kms;
    if (!Array.isArray(v) || ![...r, ...v].every(finite)) return { error: "enter all six Cartesian components (r [km], v [km/s])" };
  } else if (init.elements) {
    const el = init.elements;
    const bad = ["a_km", "e", "i_deg", "raan_deg", "argp_deg", "nu_deg"].find((k) => !finite(el[k]));
    if (bad) return { error: `enter a number for ${bad}` };
    if (el.e < 0 || el.e >= 1) return { error: `e = ${fmt(el.e)} is not an ellipse (allowed 0 ≤ e < 1)` };
    if (el.a_km <= 0) return { error: `a = ${fmt(el.a_km)} km must be positive` };
    ({ r, v } = elementsToState(el, mu));
  } else {
    return { error: "choose Keplerian elements or a Cartesian state" };
  }
  if (norm(r) === 0) return { error: "|r| = 0" };
  if (frame === "rotating") v = add(v, cross([0, 0, MOON_ROTATION_RAD_S], r));  // inertial velocity, same axes at t = 0
  const elements = stateToElements(r, v, mu);
  if (elements.a_km === null) return { error: `escape trajectory: e = ${fmt(elements.e, 4)} ≥ 1 (no closed orbit to draw)`, r, v, elements };
  const { P, Q } = pqw(elements.raan_deg * D2R, elements.i_deg * D2R, elements.argp_deg * D2R);
  const p = elements.a_km * (1 - elements.e ** 2);
  const points = [];
  for (let k = 0; k < ORBIT_POINTS; k++) {
    const nu = (2 * Math.PI * k) / (ORBIT_POINTS - 1);
    const rr = p / (1 + elements.e * Math.cos(nu));
    points.push(add(scale(P, rr * Math.cos(nu)), scale(Q, rr * Math.sin(nu))));
  }
  const rp = elements.a_km * (1 - elements.e);
  const warnings = rp <= MOON_RADIUS_KM ? [`periapsis radius ${fmt(rp, 6)} km is below the lunar surface (${MOON_RADIUS_KM} km)`] : [];
  return { r, v, elements, points, frame, warnings, periapsis: scale(P, rp), period_s: 2 * Math.PI * Math.sqrt(elements.a_km ** 3 / mu) };
}

/** Headline numbers of the preview, each with its unit: [[label, text]]. */
export function previewFacts(orbit) {
  const el = orbit.elements;
  const angle = (x) => { const a = Math.abs(x) < 1e-6 || Math.abs(x - 360) < 1e-6 ? 0 : x; return `${fmt(a, 6)} deg`; };  // round-trip noise at 0°
  const ra = el.a_km * (1 + el.e), rp = el.a_km * (1 - el.e);
  return [
    ["periapsis alt.", `${fmt(rp - MOON_RADIUS_KM, 6)} km`], ["apoapsis alt.", `${fmt(ra - MOON_RADIUS_KM, 6)} km`],
    ["period", `${fmt(orbit.period_s / 60, 5)} min`], ["a", `${fmt(el.a_km, 7)} km`], ["e", fmt(el.e, 5)],
    ["i", angle(el.i_deg)], ["Ω", angle(el.raan_deg)], ["ω", angle(el.argp_deg)], ["ν", angle(el.nu_deg)], ["|r|", `${fmt(norm(orbit.r), 7)} km`], ["|v| inertial", `${fmt(norm(orbit.v), 6)} km/s`],
  ];
}

let moonCache = null;
function moonTraces() {
  if (moonCache) return moonCache;
  const R = MOON_RADIUS_KM, nLat = 19, nLon = 37;
  const x = [], y = [], z = [];
  for (let i = 0; i < nLat; i++) {
    const lat = -Math.PI / 2 + (Math.PI * i) / (nLat - 1);
    const rx = [], ry = [], rz = [];
    for (let j = 0; j < nLon; j++) {
      const lon = (2 * Math.PI * j) / (nLon - 1);
      rx.push(R * Math.cos(lat) * Math.cos(lon)); ry.push(R * Math.cos(lat) * Math.sin(lon)); rz.push(R * Math.sin(lat));
    }
    x.push(rx); y.push(ry); z.push(rz);
  }
  const grid = { x: [], y: [], z: [] };
  const push = (pts) => { for (const q of pts) { grid.x.push(q[0]); grid.y.push(q[1]); grid.z.push(q[2]); } grid.x.push(null); grid.y.push(null); grid.z.push(null); };
  const s = 1.003 * R;
  for (let lat = -60; lat <= 60; lat += 30) push(Array.from({ length: 73 }, (_, k) => { const lo = (5 * k) * D2R, la = lat * D2R; return [s * Math.cos(la) * Math.cos(lo), s * Math.cos(la) * Math.sin(lo), s * Math.sin(la)]; }));
  for (let lon = 0; lon < 360; lon += 30) push(Array.from({ length: 37 }, (_, k) => { const la = (-90 + 5 * k) * D2R, lo = lon * D2R; return [s * Math.cos(la) * Math.cos(lo), s * Math.cos(la) * Math.sin(lo), s * Math.sin(la)]; }));
  moonCache = [
    { type: "surface", x, y, z, name: "Moon", showscale: false, hoverinfo: "skip", colorscale: [[0, "#9a9a94"], [1, "#c8c8c0"]], surfacecolor: z, opacity: 1,
      lighting: { ambient: 0.7, diffuse: 0.5 } },
    { type: "scatter3d", mode: "lines", ...grid, name: "30° grid", line: { color: "#6b6b70", width: 1 }, hoverinfo: "skip", showlegend: false },
  ];
  return moonCache;
}

/** The preview figure: Moon, selenographic axes, the orbit, periapsis and the initial position. */
export function previewFigure(orbit) {
  const R = MOON_RADIUS_KM;
  const pts = orbit.points;
  const L = 1.5 * R;
  const data = [
    ...moonTraces(),
    { type: "scatter3d", mode: "lines", x: [0, L, null, 0, 0, null, 0, 0], y: [0, 0, null, 0, L, null, 0, 0], z: [0, 0, null, 0, 0, null, 0, L],
      name: "selenographic axes", line: { color: "#555", width: 3 }, hoverinfo: "skip", showlegend: false },
    { type: "scatter3d", mode: "text", x: [L * 1.08, 0, 0], y: [0, L * 1.08, 0], z: [0, 0, L * 1.08], text: ["+X", "+Y", "+Z"], textfont: { size: 11, color: "#333" }, hoverinfo: "skip", showlegend: false },
    { type: "scatter3d", mode: "lines", name: "initial orbit (two-body)", x: pts.map((q) => q[0]), y: pts.map((q) => q[1]), z: pts.map((q) => q[2]),
      line: { color: "#1f5fa8", width: 5 }, hovertemplate: "x %{x:.1f} km<br>y %{y:.1f} km<br>z %{z:.1f} km<extra>orbit</extra>" },
    { type: "scatter3d", mode: "markers", name: "periapsis", x: [orbit.periapsis[0]], y: [orbit.periapsis[1]], z: [orbit.periapsis[2]],
      marker: { size: 4, color: "#2e8b57", symbol: "diamond" }, hovertemplate: "periapsis<extra></extra>" },
    { type: "scatter3d", mode: "markers", name: "spacecraft at the epoch", x: [orbit.r[0]], y: [orbit.r[1]], z: [orbit.r[2]],
      marker: { size: 5, color: "#d1495b" }, hovertemplate: "initial position<br>x %{x:.1f} km<br>y %{y:.1f} km<br>z %{z:.1f} km<extra></extra>" },
  ];
  const extent = Math.max(L * 1.1, ...pts.map((q) => norm(q))) * 1.05;
  const ax = (t) => ({ title: { text: t }, range: [-extent, extent], backgroundcolor: "#f7f9fb", gridcolor: "#dde3ea", zerolinecolor: "#c5ced8", showspikes: false });
  return {
    data,
    layout: {
      ...BASE_LAYOUT, hovermode: "closest", height: 460, margin: { l: 0, r: 0, t: 26, b: 0 }, uirevision: "keep-camera",
      legend: { orientation: "h", x: 0, y: 1, yanchor: "bottom", font: { size: 10.5 } },
      scene: { aspectmode: "cube", domain: { x: [0, 1], y: [0, 1] }, xaxis: ax("x [km]"), yaxis: ax("y [km]"), zaxis: ax("z [km]"),
        camera: { eye: { x: 1.55, y: -1.55, z: 0.85 } } },
    },
  };
}

/** Redraws the preview in ``plotEl`` (facts in ``factsEl``, problems in ``msgEl``) from a spec. */
export async function drawPreview(plotEl, factsEl, msgEl, spec) {
  const orbit = initialOrbit(spec);
  plotEl.dataset.rendered = "false";
  if (orbit.error) {
    msgEl.textContent = `No preview: ${orbit.error}.`;
    msgEl.classList.add("error");
    plotEl.dataset.state = "error";
    return orbit;
  }
  msgEl.textContent = orbit.warnings.length ? orbit.warnings.join("; ")
    : `Two-body conic from the ${spec.initial.cartesian ? "Cartesian state" : "elements"} (${orbit.frame} frame), μ = ${MU_MOON_KM3_S2} km³/s², axes of the selenographic frame at the epoch; the propagated orbit precesses under the full force model.`;
  msgEl.classList.toggle("error", orbit.warnings.length > 0);
  factsEl.replaceChildren(...previewFacts(orbit).map(([k, v]) => {
    const item = document.createElement("div"); item.className = "summary-item";
    const dt = document.createElement("dt"); dt.textContent = k;
    const dd = document.createElement("dd"); dd.textContent = v;
    item.append(dt, dd); return item;
  }));
  const fig = previewFigure(orbit);
  await Plotly.react(plotEl, fig.data, fig.layout, PLOT_CONFIG);
  plotEl.dataset.state = "ok";
  plotEl.dataset.rendered = "true";
  plotEl.dataset.version = String(Number(plotEl.dataset.version || 0) + 1);
  return orbit;
}
