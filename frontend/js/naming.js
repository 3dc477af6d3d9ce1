// Run names that follow the edits: a job submitted from the editor is named after the preset (or
// job) it started from plus what was changed ("Thesis Fig 5.22 · 1 d · w3 3"), so two runs of one
// preset are told apart in the result title, the jobs list, the compare list and overlay legends.

import { fmt, unitFromName } from "./units.js";

const IGNORED = new Set(["name", "title", "source", "notes", "kind"]);
const SHORT = { switch_latitude_deg: "lat", node_window_deg: "node window", output_step_s: "step", dry_mass_kg: "dry", propellant_kg: "propellant" };
const UNIT_SHORT = { deg: "°", days: "d" };
const DURATION_RE = /\b\d+(?:\.\d+)?(?:\s|-)?(?:days?|d)\b/i;

/** {dotted.path: value} of every leaf (arrays kept whole). */
export function flatten(obj, prefix = "", out = {}) {
  for (const [k, v] of Object.entries(obj || {})) {
    const path = prefix ? `${prefix}.${k}` : k;
    if (v && typeof v === "object" && !Array.isArray(v)) flatten(v, path, out);
    else out[path] = v;
  }
  return out;
}

/** [{path, value}] of the leaves of ``spec`` that differ from ``base`` (meta fields left out). */
export function changedFields(base, spec) {
  const a = flatten(base), b = flatten(spec);
  const paths = new Set([...Object.keys(a), ...Object.keys(b)]);
  const out = [];
  for (const p of paths) {
    if (IGNORED.has(p.split(".")[0])) continue;
    if (JSON.stringify(a[p]) !== JSON.stringify(b[p])) out.push({ path: p, value: b[p] });
  }
  return out;
}

function valueText(v) {
  if (typeof v === "number") return fmt(v, 4);
  if (Array.isArray(v)) return `[${v.map((x) => (typeof x === "number" ? fmt(x, 4) : String(x))).join(", ")}]`;
  if (v === undefined || v === null) return "none";
  if (typeof v === "boolean") return v ? "on" : "off";
  return String(v);
}

/** "1 d", "w3 3", "lat 15°", "degree 10", "thruster NEXT": one change, short. */
export function changeText({ path, value }) {
  const leaf = path.split(".").pop();
  if (leaf === "duration_days") return `${valueText(value)} d`;
  if (leaf === "duration_s" && typeof value === "number") return `${fmt(value / 86400, 4)} d`;
  const unit = unitFromName(leaf);
  const base = SHORT[leaf] || (unit ? leaf.replace(/_[A-Za-z0-9]+$/, "") : leaf).replace(/_/g, " ");
  const u = unit ? (UNIT_SHORT[unit] ?? ` ${unit}`) : "";
  return `${base} ${valueText(value)}${typeof value === "number" ? u : ""}`;
}

function durationText(spec) {
  if (typeof spec.duration_days === "number") return `${fmt(spec.duration_days, 4)} d`;
  if (typeof spec.duration_s === "number") return `${fmt(spec.duration_s / 86400, 4)} d`;
  return "";
}

/** A readable name for a spec with none: "formation static · earth · 365.25 d", "control scheduled · 1 d". */
export function fallbackName(spec, id = "") {
  if (!spec || !spec.kind) return id ? `job ${id.slice(0, 8)}` : "job";
  const parts = [];
  if (spec.kind === "formation") {
    const law = typeof spec.law === "string" ? spec.law : spec.law?.type || spec.law?.law || "";
    parts.push(`formation ${law}`.trim());
    if (spec.target?.central_body) parts.push(spec.target.central_body);
  } else if (spec.kind === "control") {
    parts.push(`control ${spec.controller?.mode || ""}`.trim());
    if (spec.propulsion?.thruster) parts.push(spec.propulsion.thruster);
  } else {
    parts.push(spec.kind);
    if (spec.gravity?.degree !== undefined) parts.push(`${spec.gravity.model || ""} ${spec.gravity.degree}×${spec.gravity.order ?? spec.gravity.degree}`.trim());
  }
  const d = durationText(spec);
  if (d) parts.push(d);
  return parts.join(" · ");
}

/**
 * The name of ``spec`` run from ``base`` ({label, spec}): the base's label with its duration
 * phrase replaced by the run's, then up to four changed fields.
 */
export function deriveName(base, spec, maxChanges = 4) {
  if (!base) return fallbackName(spec);
  let head = base.label || fallbackName(base.spec);
  let changes = changedFields(base.spec, spec);
  const dur = changes.find((c) => c.path === "duration_days" || c.path === "duration_s");
  if (dur && DURATION_RE.test(head)) {
    head = head.replace(DURATION_RE, durationText(spec));
    changes = changes.filter((c) => c !== dur);
  } else if (dur) {
    changes = [dur, ...changes.filter((c) => c !== dur)];
  }
  const parts = changes.slice(0, maxChanges).map(changeText);
  if (changes.length > maxChanges) parts.push(`+${changes.length - maxChanges} more`);
  return [head, ...parts].join(" · ").slice(0, 200);
}

/** Labels made distinct: repeated ones get the job id's first characters. */
export function distinctLabels(items) {
  const count = new Map();
  for (const it of items) count.set(it.label, (count.get(it.label) || 0) + 1);
  return items.map((it) => (count.get(it.label) > 1 ? `${it.label} (${it.id.slice(0, 6)})` : it.label));
}

/**
 * Overlay legends: each job's name plus the fields in which the overlaid specs differ (and its name
 * does not already say), so "Thesis Fig 5.4 · w3 1" and "… · w3 3" are told apart at a glance.
 * items: [{id, label, spec}]; repeated labels still get the id's first characters.
 */
export function overlayLabels(items, maxFields = 3) {
  const flat = items.map((it) => flatten(it.spec || {}));
  const paths = [...new Set(flat.flatMap((f) => Object.keys(f)))].filter((p) => !IGNORED.has(p.split(".")[0]));
  const differing = paths.filter((p) => new Set(flat.map((f) => JSON.stringify(f[p]))).size > 1);
  const labelled = items.map((it, k) => {
    const extra = differing.map((path) => changeText({ path, value: flat[k][path] })).filter((text) => !it.label.includes(text));
    return { id: it.id, label: [it.label, ...extra.slice(0, maxFields)].join(" · ") };
  });
  return distinctLabels(labelled);
}
