// Field names carry their units (a_km, dv_ms, thrust_N); this module turns a name and its
// JSON-schema description into a label, a unit and a range hint, and formats numbers.

const SUFFIX_UNITS = [
  ["_km3_s2", "km³/s²"], ["_m3_s2", "m³/s²"], ["_kms2", "km/s²"], ["_ms2", "m/s²"], ["_kms", "km/s"], ["_ms", "m/s"], ["_km", "km"], ["_m", "m"],
  ["_deg", "deg"], ["_rad", "rad"], ["_days", "days"], ["_s", "s"], ["_N", "N"], ["_kg", "kg"],
  ["_kmh", "km/h"],
];

// Conventional symbols of the osculating elements and other quantities.
const SYMBOLS = {
  a_km: "a", e: "e", i_deg: "i", raan_deg: "Ω", argp_deg: "ω", nu_deg: "ν", r_km: "r", v_kms: "v",
  w1: "w₁", w2: "w₂", w3: "w₃", isp_s: "Isp", rtol: "rtol", atol_km: "atol",
};

/** {unit, text} from a description such as "semimajor axis [km]". */
export function splitDescription(description) {
  if (!description) return { unit: null, text: "" };
  const m = description.match(/^(.*?)\s*\[([^\]]+)\]\s*(.*)$/);
  if (!m) return { unit: null, text: description };
  return { unit: m[2], text: `${m[1]}${m[3] ? " " + m[3] : ""}`.trim() };
}

export function unitFromName(name) {
  for (const [suffix, unit] of SUFFIX_UNITS) if (name.endsWith(suffix)) return unit;
  return null;
}

/** "km^3/s^2" -> "km³/s²" (the schema's plain-text units, typeset). */
export function prettyUnit(unit) {
  return unit.replace(/\^2/g, "²").replace(/\^3/g, "³").replace(/\^-1/g, "⁻¹").replace(/\^-2/g, "⁻²");
}

/** What a form shows for one field: label, unit (or null), longer help text. */
export function describeField(name, schema) {
  const { unit, text } = splitDescription(schema.description);
  const base = name.replace(/_(km3_s2|m3_s2|kms2|ms2|kms|ms|km|m|deg|rad|days|s|N|kg)$/, "");
  const pretty = base.replace(/_/g, " ");
  const symbol = SYMBOLS[name];
  const label = symbol ? symbol : pretty.charAt(0).toUpperCase() + pretty.slice(1);
  const resolvedUnit = unit && unit !== "-" ? prettyUnit(unit) : (unit === "-" ? "–" : unitFromName(name));
  return { label, unit: resolvedUnit, help: text || (symbol ? pretty : ""), name };
}

/** "1737.4 < a ≤ 100000 km" from ge/le/gt/lt keywords, or "" when unbounded. */
export function rangeHint(label, schema, unit) {
  const lo = schema.exclusiveMinimum ?? schema.minimum;
  const hi = schema.exclusiveMaximum ?? schema.maximum;
  if (lo === undefined && hi === undefined) return "";
  const u = unit && unit !== "–" ? ` ${unit}` : "";
  const left = lo === undefined ? "" : `${fmt(lo)} ${schema.exclusiveMinimum !== undefined ? "<" : "≤"} `;
  const right = hi === undefined ? "" : ` ${schema.exclusiveMaximum !== undefined ? "<" : "≤"} ${fmt(hi)}`;
  return `${left}${label}${right}${u}`;
}

/** Compact number formatting that keeps significant digits. */
export function fmt(x, digits = 6) {
  if (x === null || x === undefined || Number.isNaN(x)) return "—";
  if (typeof x !== "number") return String(x);
  if (x === 0) return "0";
  const ax = Math.abs(x);
  if (ax >= 1e6 || ax < 1e-3) return x.toExponential(Math.max(1, digits - 3)).replace(/\.?0+e/, "e").replace("e+", "e");
  return String(Number(x.toPrecision(digits)));
}

/** A number with its unit: "12.3 m/s". */
export function withUnit(x, unit, digits = 5) {
  return unit ? `${fmt(x, digits)} ${unit}` : fmt(x, digits);
}

/** Time axis for a span of seconds: days for long runs, hours or minutes for short ones. */
export function timeAxis(spanSeconds, prefer) {
  if (prefer === "days" || (!prefer && spanSeconds >= 2 * 86400)) return { scale: 1 / 86400, unit: "days" };
  if (spanSeconds >= 3 * 3600) return { scale: 1 / 3600, unit: "h" };
  if (spanSeconds >= 600) return { scale: 1 / 60, unit: "min" };
  return { scale: 1, unit: "s" };
}
