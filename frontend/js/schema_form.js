// The scenario editor's form, generated from the job spec's JSON schema (GET /api/schema).
// The pydantic models are the one source of truth: field names, units (in names and
// descriptions), allowed ranges and defaults all come from the schema; this module only
// decides how to draw each kind of schema node and checks values before submit.

import { describeField, rangeHint, fmt } from "./units.js";

// Groups that are usually left alone open collapsed.
const ADVANCED_GROUPS = new Set(["integrator", "events"]);
// Friendlier group titles for known top-level blocks; anything else uses its field name.
const GROUP_TITLES = {
  initial: "Initial state", gravity: "Gravity field", perturbations: "Third bodies and rotation",
  integrator: "Integrator", events: "Events", controller: "Controller", spacecraft: "Spacecraft",
  target: "Target orbit", law: "Control law", chaser: "Chaser", formation: "Formation",
  requirements: "Requirements (for the feasibility verdict)",
};
// Sibling optional blocks of which the spec wants exactly one (a radio choice).
const EXCLUSIVE_CHOICES = [["elements", "cartesian"]];
// Optional top-level blocks (``X | None``) drawn as groups of their own, switched on inside: [title, inner title].
const OPTIONAL_GROUPS = { propulsion: ["Propulsion", "Thruster, masses and propellant"] };
const VECTOR_COMPONENTS = ["x", "y", "z"];

let uid = 0;
const nextId = (path) => `f-${path.replace(/[^a-zA-Z0-9_-]/g, "-")}-${++uid}`;

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "class") node.className = v;
    else if (k === "text") node.textContent = v;
    else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else node.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children.flat()) if (c !== null && c !== undefined) node.append(c);
  return node;
}

/** Resolves $ref against the root schema's $defs, keeping the referencing node's own keywords. */
class SchemaResolver {
  constructor(root) { this.defs = root.$defs || root.definitions || {}; }
  resolve(node) {
    if (!node || !node.$ref) return node || {};
    const name = node.$ref.split("/").pop();
    const { $ref, ...rest } = node;
    return { ...this.resolve(this.defs[name]), ...rest };
  }
  /** {inner, nullable} for `X | None` (anyOf [X, null]). */
  unwrapNullable(node) {
    const options = node.anyOf || node.oneOf;
    if (!options) return { inner: this.resolve(node), nullable: false };
    const nonNull = options.filter((o) => o.type !== "null");
    if (nonNull.length === 1 && options.length === 2) {
      const { anyOf, oneOf, ...outer } = node;
      return { inner: { ...this.resolve(nonNull[0]), ...outer }, nullable: true };
    }
    return { inner: node, nullable: false };
  }
  /** Variants of a discriminated union: [{value, schema}] and the discriminator property. */
  unionVariants(node) {
    const options = (node.oneOf || node.anyOf || []).filter((o) => o.type !== "null");
    if (options.length < 2) return null;
    const resolved = options.map((o) => this.resolve(o));
    if (!resolved.every((s) => s.type === "object" || s.properties)) return null;
    let prop = node.discriminator?.propertyName;
    if (!prop) {
      const first = Object.entries(resolved[0].properties || {}).find(([, p]) => p.const !== undefined || p.enum?.length === 1);
      prop = first?.[0];
    }
    if (!prop) return null;
    const variants = resolved.map((s) => {
      const p = s.properties?.[prop] || {};
      return { value: p.const ?? p.enum?.[0] ?? p.default, schema: s };
    });
    if (variants.some((v) => v.value === undefined)) return null;
    return { prop, variants };
  }
}

/** One input of the form: knows its dotted path, draws itself, reads, writes and checks its value. */
class Field {
  constructor(form, path, name, schema, required) {
    this.form = form; this.path = path; this.name = name; this.schema = schema; this.required = required;
    this.info = describeField(name, schema);
    this.id = nextId(path);
    this.errorEl = el("div", { class: "field-error", id: `${this.id}-err`, role: "alert" });
  }
  get defaultValue() { return this.schema.default; }
  showError(msg) {
    this.errorEl.textContent = msg || "";
    this.root?.classList.toggle("invalid", Boolean(msg));
    for (const input of this.inputs()) input.setAttribute("aria-invalid", msg ? "true" : "false");
  }
  inputs() { return this.input ? [this.input] : []; }
  focus() {
    this.form.reveal?.(this);
    let node = this.root;
    while (node) { if (node.tagName === "DETAILS") node.open = true; node = node.parentElement; }
    (this.inputs()[0] || this.root)?.focus?.();
    this.root?.scrollIntoView?.({ block: "center" });
  }
  /** [{path, msg}] for this field (and its children); shows or clears the message. */
  validate() {
    const msg = this.check();
    this.showError(msg);
    return msg ? [{ path: this.path, msg, field: this }] : [];
  }
  check() { return null; }
  fields() { return [this]; }
  /**
   * Suppressed: another block of the spec sets this value (e.g. the propulsion block sets the
   * mass, Isp and thrust cap), so the field is disabled, says why, and is left out of the spec.
   */
  suppress(on, note = "", { restore = true } = {}) {
    const was = Boolean(this.suppressed);
    this.suppressed = Boolean(on);
    if (!this.root) return;
    this.root.classList.toggle("suppressed", this.suppressed);
    for (const input of this.inputs()) {
      input.disabled = this.suppressed;
      if (input.tagName !== "INPUT" || input.type === "checkbox" || was === this.suppressed) continue;
      if (this.suppressed) {  // the value is held (and shown as not used) until the block is switched off
        input.dataset.held = input.value; input.dataset.placeholder = input.placeholder;
        input.value = ""; input.placeholder = "not used";
      } else {
        if (restore && input.dataset.held !== undefined) input.value = input.dataset.held;
        input.placeholder = input.dataset.placeholder ?? input.placeholder;
        delete input.dataset.held; delete input.dataset.placeholder;
      }
    }
    let noteEl = this.root.querySelector(":scope > .field-suppressed");
    if (this.suppressed && note) {
      if (!noteEl) { noteEl = el("div", { class: "field-suppressed" }); this.root.append(noteEl); }
      noteEl.textContent = note;
    } else noteEl?.remove();
    if (this.suppressed) this.showError(null);
  }
  wire(input) {
    input.addEventListener("change", () => { this.validate(); this.form.changed(); });
    input.addEventListener("input", () => { if (this.root.classList.contains("invalid")) this.validate(); this.form.changed(); });
  }
  labelled(control, { unit = this.info.unit, hint = "" } = {}) {
    const label = el("label", { for: this.id }, el("span", { class: "label-main", text: this.info.label }));
    if (this.info.help) label.append(el("span", { class: "label-help", text: this.info.help }));
    const hintEl = el("div", { class: "field-hint", id: `${this.id}-hint`, text: hint });
    const describedBy = `${this.id}-hint ${this.id}-err`;
    for (const input of this.inputs()) input.setAttribute("aria-describedby", describedBy);
    this.root = el("div", { class: "field", "data-path": this.path, title: this.path },
      label,
      el("div", { class: "control" }, control, unit ? el("span", { class: "unit", text: unit }) : null),
      hintEl, this.errorEl);
    return this.root;
  }
}

function parseNumber(text) {
  const s = String(text).trim().replace(/\s+/g, "");
  if (s === "") return { empty: true };
  const x = Number(s);
  if (!Number.isFinite(x)) return { error: `"${text}" is not a number` };
  return { value: x };
}

function rangeError(x, schema, label, unit) {
  const u = unit && unit !== "–" ? ` ${unit}` : "";
  const tooLow = (schema.minimum !== undefined && x < schema.minimum) || (schema.exclusiveMinimum !== undefined && x <= schema.exclusiveMinimum);
  const tooHigh = (schema.maximum !== undefined && x > schema.maximum) || (schema.exclusiveMaximum !== undefined && x >= schema.exclusiveMaximum);
  if (tooLow || tooHigh) return `${fmt(x)}${u} is outside the allowed range ${rangeHint(label, schema, unit)}`;
  return null;
}

class NumberField extends Field {
  constructor(form, path, name, schema, required, nullable) {
    super(form, path, name, schema, required);
    this.nullable = nullable;
    this.integer = schema.type === "integer";
    this.input = el("input", { id: this.id, type: "text", inputmode: this.integer ? "numeric" : "decimal", spellcheck: "false",
      autocomplete: "off", class: "num", name: path, placeholder: nullable ? "auto" : "", "aria-required": required && !nullable ? "true" : null });
    this.wire(this.input);
  }
  render() {
    const hint = [this.integer ? "integer" : "", rangeHint(this.info.label, this.schema, this.info.unit)].filter(Boolean).join(", ");
    return this.labelled(this.input, { hint: hint + (this.nullable ? (hint ? "; " : "") + "empty = automatic" : "") });
  }
  set(v) { this.input.value = v === undefined ? (this.defaultValue ?? "") : (v === null ? "" : String(v)); }
  get() {
    const p = parseNumber(this.input.value);
    if (p.empty) return this.nullable ? null : undefined;
    return p.value ?? this.input.value;  // keep the bad text so the server names it too
  }
  check() {
    const p = parseNumber(this.input.value);
    if (p.empty) return this.nullable || !this.required ? null : "required";
    if (p.error) return p.error;
    if (this.integer && !Number.isInteger(p.value)) return `${this.input.value} is not an integer`;
    return rangeError(p.value, this.schema, this.info.label, this.info.unit);
  }
}

class TextField extends Field {
  constructor(form, path, name, schema, required, nullable) {
    super(form, path, name, schema, required);
    this.nullable = nullable;
    this.isEpoch = name === "epoch" || /ISO 8601/i.test(schema.description || "");
    this.input = el("input", { id: this.id, type: "text", name: path, spellcheck: "false", autocomplete: "off",
      class: this.isEpoch ? "epoch" : "", placeholder: this.isEpoch ? "YYYY-MM-DDThh:mm:ssZ" : (nullable ? "optional" : ""),
      maxlength: schema.maxLength });
    this.wire(this.input);
  }
  render() { return this.labelled(this.input, { hint: this.isEpoch ? "UTC, ISO 8601" : "" }); }
  set(v) { this.input.value = v === undefined ? (this.defaultValue ?? "") : (v ?? ""); }
  get() {
    const s = this.input.value.trim();
    if (s === "") return this.nullable ? null : undefined;
    return s;
  }
  check() {
    const s = this.input.value.trim();
    if (s === "") return this.nullable || !this.required ? null : "required";
    if (this.schema.maxLength && s.length > this.schema.maxLength) return `at most ${this.schema.maxLength} characters`;
    if (this.isEpoch) {
      if (!/^\d{4}-\d{2}-\d{2}([T ]\d{2}:\d{2}(:\d{2}(\.\d+)?)?)?(Z|[+-]00:00)?$/.test(s) || Number.isNaN(Date.parse(s.replace(" ", "T"))))
        return `"${s}" is not an ISO 8601 UTC date-time such as 2007-03-01T00:00:00Z`;
    }
    return null;
  }
}

class EnumField extends Field {
  constructor(form, path, name, schema, required, nullable) {
    super(form, path, name, schema, required);
    this.nullable = nullable;
    this.input = el("select", { id: this.id, name: path });
    // what null means, when the spec says (e.g. "auto (pec)": the service picks); otherwise no value at all
    if (nullable) this.input.append(el("option", { value: "", text: schema["x-null-label"] || "(none)" }));
    for (const v of schema.enum) this.input.append(el("option", { value: JSON.stringify(v), text: String(v) }));
    this.wire(this.input);
  }
  render() { return this.labelled(this.input); }
  set(v) {
    const value = v === undefined ? this.defaultValue : v;
    this.input.value = value === null || value === undefined ? (this.nullable ? "" : JSON.stringify(this.schema.enum[0])) : JSON.stringify(value);
    if (this.input.selectedIndex < 0) {  // a value the schema does not offer: show it so the server can name it
      this.input.append(el("option", { value: JSON.stringify(value), text: `${value} (not allowed)` }));
      this.input.value = JSON.stringify(value);
    }
  }
  get() { return this.input.value === "" ? null : JSON.parse(this.input.value); }
  check() {
    const v = this.get();
    if (v === null) return this.nullable ? null : "required";
    return this.schema.enum.includes(v) ? null : `must be one of ${this.schema.enum.join(", ")}`;
  }
}

/**
 * A string field whose allowed values come from the service rather than the schema (the thruster
 * catalog, GET /api/thrusters): a select. ``choices``: [{value, label, title}]; ``describe(value)``
 * gives the line shown under it ({text, title}: limits visible, sources on hover).
 */
class ChoiceField extends Field {
  constructor(form, path, name, schema, required, { choices, describe }) {
    super(form, path, name, schema, required);
    this.choices = choices; this.describe = describe;
    this.input = el("select", { id: this.id, name: path, class: "choice-select" });
    for (const c of choices) this.input.append(el("option", { value: c.value, text: c.label, title: c.title || null }));
    this.detail = el("div", { class: "choice-detail", id: `${this.id}-detail`, "aria-live": "polite" });
    this.input.addEventListener("change", () => this.showDetail());
    this.wire(this.input);
  }
  render() {
    const root = this.labelled(this.input);
    root.classList.add("field-wide");
    root.append(this.detail);
    this.input.setAttribute("aria-describedby", `${this.input.getAttribute("aria-describedby")} ${this.id}-detail`);
    return root;
  }
  showDetail() {
    const d = this.describe?.(this.get()) || {};
    this.detail.replaceChildren(...(d.nodes || [document.createTextNode(d.text || "")]));
    this.detail.title = d.title || "";
    this.input.title = d.title || this.path;
  }
  set(v) {
    const value = v === undefined ? (this.defaultValue ?? this.choices[0]?.value) : v;
    this.input.value = value ?? "";
    if (value !== undefined && value !== null && this.input.value !== value) {  // not offered: shown so the server names it
      this.input.append(el("option", { value, text: `${value} (not in the catalog)` }));
      this.input.value = value;
    }
    this.showDetail();
  }
  get() { return this.input.value === "" ? undefined : this.input.value; }
  check() { return this.input.value === "" && this.required ? "required" : null; }
}

class ConstField extends Field {
  render() {
    this.input = el("output", { id: this.id, class: "const", text: String(this.schema.const) });
    return this.labelled(this.input);
  }
  set() {}
  get() { return this.schema.const; }
}

class BoolField extends Field {
  constructor(form, path, name, schema, required) {
    super(form, path, name, schema, required);
    this.input = el("input", { id: this.id, type: "checkbox", name: path });
    this.wire(this.input);
  }
  render() {
    this.root = el("div", { class: "field field-bool", "data-path": this.path, title: this.path },
      el("label", { for: this.id }, this.input, el("span", { class: "label-main", text: this.info.label }),
        this.info.help ? el("span", { class: "label-help", text: this.info.help }) : null),
      this.errorEl);
    this.input.setAttribute("aria-describedby", `${this.id}-err`);
    return this.root;
  }
  set(v) { this.input.checked = Boolean(v === undefined ? this.defaultValue : v); }
  get() { return this.input.checked; }
}

/** Fixed-length numeric vector (a Cartesian position or velocity). */
class VectorField extends Field {
  constructor(form, path, name, schema, required) {
    super(form, path, name, schema, required);
    this.length = schema.minItems;
    this.items = Array.from({ length: this.length }, (_, k) => {
      const input = el("input", { id: k === 0 ? this.id : `${this.id}-${k}`, type: "text", inputmode: "decimal", class: "num",
        spellcheck: "false", autocomplete: "off", name: `${path}[${k}]`, "aria-label": `${this.info.label} ${VECTOR_COMPONENTS[k] || k}` });
      this.wire(input);
      return input;
    });
  }
  inputs() { return this.items; }
  render() {
    const row = el("div", { class: "vector" }, this.items.map((input, k) =>
      el("span", { class: "component" }, el("span", { class: "component-name", text: VECTOR_COMPONENTS[k] || String(k) }), input)));
    const root = this.labelled(row, { hint: `${this.length} components` });
    root.classList.add("field-wide");
    return root;
  }
  set(v) {
    const value = v === undefined ? this.defaultValue : v;
    this.items.forEach((input, k) => {
      input.value = Array.isArray(value) && value[k] !== undefined ? String(value[k]) : "";
      input.placeholder = value === undefined && !this.required ? "default" : "";
    });
  }
  get() {
    const values = this.items.map((input) => parseNumber(input.value));
    if (values.every((p) => p.empty)) return undefined;
    return values.map((p, k) => p.value ?? this.items[k].value);
  }
  check() {
    const values = this.items.map((input) => parseNumber(input.value));
    if (values.every((p) => p.empty)) return this.required ? "required" : null;
    const k = values.findIndex((p) => p.empty || p.error);
    if (k >= 0) return `component ${VECTOR_COMPONENTS[k]}: ${values[k].error || "required"}`;
    return null;
  }
}

/** Variable-length list of numbers, typed as "0, 30, -30". Left untouched and absent from the spec,
 * it is omitted, so the service applies its own default list (schemas do not show factory defaults). */
class NumberListField extends Field {
  constructor(form, path, name, schema, required) {
    super(form, path, name, schema, required);
    this.itemSchema = schema.items || {};
    this.explicit = false;
    this.input = el("input", { id: this.id, type: "text", name: path, spellcheck: "false", autocomplete: "off", class: "num" });
    this.input.addEventListener("input", () => { this.explicit = true; });
    this.wire(this.input);
  }
  render() {
    const r = rangeHint("each", this.itemSchema, this.info.unit);
    return this.labelled(this.input, { hint: `comma-separated${r ? "; " + r : ""}` });
  }
  set(v) {
    const value = v === undefined ? this.defaultValue : v;
    this.explicit = value !== undefined;
    this.input.placeholder = this.explicit ? "none" : "service default";
    this.input.value = Array.isArray(value) ? value.join(", ") : String(value ?? "");
  }
  parts() { return this.input.value.split(/[,;\s]+/).filter((s) => s !== ""); }
  get() {
    if (!this.explicit && !this.parts().length) return undefined;
    return this.parts().map((s) => { const p = parseNumber(s); return p.value ?? s; });
  }
  check() {
    for (const s of this.parts()) {
      const p = parseNumber(s);
      if (p.error) return p.error;
      const r = rangeError(p.value, this.itemSchema, "each", this.info.unit);
      if (r) return r;
    }
    if (this.schema.minItems && this.explicit && this.parts().length < this.schema.minItems) return `at least ${this.schema.minItems} values`;
    if (this.schema.maxItems && this.parts().length > this.schema.maxItems) return `at most ${this.schema.maxItems} values`;
    return null;
  }
}

/** Anything the form has no widget for: edited as JSON. */
class JsonField extends Field {
  constructor(form, path, name, schema, required) {
    super(form, path, name, schema, required);
    this.input = el("textarea", { id: this.id, name: path, rows: 3, spellcheck: "false", class: "json" });
    this.wire(this.input);
  }
  render() { return this.labelled(this.input, { hint: "JSON" }); }
  set(v) { const value = v === undefined ? this.defaultValue : v; this.input.value = value === undefined ? "" : JSON.stringify(value); }
  get() { const s = this.input.value.trim(); if (!s) return undefined; try { return JSON.parse(s); } catch { return s; } }
  check() {
    const s = this.input.value.trim();
    if (!s) return this.required ? "required" : null;
    try { JSON.parse(s); return null; } catch (err) { return `not valid JSON (${err.message})`; }
  }
}

/** A nested block of fields, drawn as a fieldset; unknown keys are kept so the server can name them. */
class ObjectField extends Field {
  constructor(form, path, name, schema, required, { title, collapsible = false, open = true, omit = [] } = {}) {
    super(form, path, name, schema, required);
    this.title = title; this.collapsible = collapsible; this.open = open; this.omit = new Set(omit);
    this.children = new Map();
    this.extra = {};
    this.choice = null;
  }
  render() {
    const props = this.schema.properties || {};
    const required = new Set(this.schema.required || []);
    const names = Object.keys(props).filter((n) => !this.omit.has(n));
    const exclusive = EXCLUSIVE_CHOICES.find((group) => group.every((n) => names.includes(n) && this.form.resolver.unwrapNullable(props[n]).nullable));
    const body = el("div", { class: "group-body" });
    for (const name of names) {
      if (exclusive && exclusive.includes(name)) {
        if (name === exclusive[0]) body.append(this.renderChoice(exclusive, props));
        continue;
      }
      const path = `${this.path ? this.path + "." : ""}${name}`;
      const picked = this.form.siblingSelectedVariants(props, name, this.children);
      const child = picked
        ? new SelectedUnionField(this.form, path, name, props[name], required.has(name), picked.selector, picked.variants)
        : this.form.makeField(path, name, props[name], required.has(name));
      this.children.set(name, child);
      body.append(child.render());
    }
    const legendText = this.title || (this.info.label + (this.info.help ? ` — ${this.info.help}` : ""));
    if (this.collapsible) {
      this.root = el("details", { class: "group", "data-path": this.path }, el("summary", { text: legendText }), this.errorEl, body);
      this.root.open = this.open;
    } else {
      this.root = el("fieldset", { class: "group", "data-path": this.path }, el("legend", { text: legendText }), this.errorEl, body);
    }
    return this.root;
  }
  /** Radio buttons choosing one of several optional blocks (e.g. elements or Cartesian state). */
  renderChoice(names, props) {
    const groupName = nextId(`${this.path}-choice`);
    const panes = new Map();
    const radios = el("div", { class: "choice", role: "radiogroup", "aria-label": names.join(" or ") });
    for (const name of names) {
      const { inner } = this.form.resolver.unwrapNullable(props[name]);
      const child = new ObjectField(this.form, `${this.path ? this.path + "." : ""}${name}`, name, inner, false,
        { title: inner.description || inner.title || name });
      this.children.set(name, child);
      const pane = child.render();
      panes.set(name, pane);
      const radio = el("input", { type: "radio", name: groupName, value: name, id: `${groupName}-${name}` });
      radio.addEventListener("change", () => { this.selectChoice(name); this.form.changed(); });
      radios.append(el("label", { for: radio.id, class: "choice-option" }, radio, el("span", { text: name === "cartesian" ? "Cartesian state" : name === "elements" ? "Keplerian elements" : name })));
    }
    this.choice = { names, panes, radios };
    return el("div", { class: "choice-block" }, radios, ...panes.values());
  }
  selectChoice(name) {
    if (!this.choice) return;
    this.choice.selected = name;
    for (const [n, pane] of this.choice.panes) pane.hidden = n !== name;
    for (const radio of this.choice.radios.querySelectorAll("input")) radio.checked = radio.value === name;
  }
  set(v) {
    const value = v && typeof v === "object" ? v : {};
    this.extra = {};
    for (const [k, val] of Object.entries(value)) if (!this.children.has(k) && !this.omit.has(k)) this.extra[k] = val;
    for (const [name, child] of this.children) child.set(value[name]);
    if (this.choice) this.selectChoice(this.choice.names.find((n) => value[n] !== undefined && value[n] !== null) || this.choice.names[0]);
  }
  get() {
    const out = {};
    for (const [name, child] of this.children) {
      if (this.choice && this.choice.names.includes(name)) {
        if (name === this.choice.selected) out[name] = child.get();
        continue;
      }
      if (child.suppressed) continue;
      const v = child.get();
      if (v !== undefined) out[name] = v;
    }
    return { ...out, ...this.extra };
  }
  fields() {
    const out = [this];
    for (const child of this.children.values()) out.push(...child.fields());
    return out;
  }
  validate() {
    this.showError(null);
    const errors = [];
    for (const [name, child] of this.children) {
      if (this.choice && this.choice.names.includes(name) && name !== this.choice.selected) { child.fields().forEach((f) => f.showError(null)); continue; }
      if (child.suppressed) continue;
      errors.push(...child.validate());
    }
    return errors;
  }
  focus() { super.focus(); }
}

/** `Block | None`: a checkbox turns the block on or off. */
class NullableObjectField extends Field {
  constructor(form, path, name, schema, required) {
    super(form, path, name, schema, required);
    this.inner = new ObjectField(form, path, name, schema, required);
    this.toggle = el("input", { type: "checkbox", id: this.id });
    this.toggle.addEventListener("change", () => { this.inner.root.hidden = !this.toggle.checked; this.form.changed(); });
  }
  render() {
    this.root = el("div", { class: "nullable-block", "data-path": `${this.path}?` },
      el("label", { for: this.id, class: "field-bool" }, this.toggle, el("span", { class: "label-main", text: `Use ${this.info.label}` })),
      this.inner.render());
    return this.root;
  }
  /** Drawn as a top-level group of its own (the propulsion block): a collapsible box with the switch inside. */
  renderGroup(title, innerTitle) {
    this.inner.title = innerTitle;
    const body = el("div", { class: "group-body" },
      el("label", { for: this.id, class: "field-bool block-switch" }, this.toggle,
        el("span", { class: "label-main", text: `Use a ${title.toLowerCase()} block` }),
        this.info.help ? el("span", { class: "label-help", text: this.info.help }) : null),
      this.inner.render());
    this.root = el("details", { class: "group optional-group", "data-path": `${this.path}?` }, el("summary", { text: title }), body);
    this.root.open = true;
    return this.root;
  }
  set(v) { this.toggle.checked = v !== undefined && v !== null; this.inner.root.hidden = !this.toggle.checked; this.inner.set(v ?? {}); }
  get() { return this.toggle.checked ? this.inner.get() : null; }
  fields() { return this.inner.fields(); }
  validate() { return this.toggle.checked ? this.inner.validate() : []; }
  showError(msg) { this.inner.showError(msg); }
}

/** A discriminated union (e.g. a formation control law): pick the variant, then edit its fields. */
class UnionField extends Field {
  constructor(form, path, name, schema, required, union) {
    super(form, path, name, schema, required);
    this.union = union;
    this.select = el("select", { id: this.id, name: `${path}.${union.prop}` });
    for (const v of union.variants) this.select.append(el("option", { value: JSON.stringify(v.value), text: `${v.value}${v.schema.description ? " — " + v.schema.description : ""}` }));
    this.select.addEventListener("change", () => { this.show(JSON.parse(this.select.value)); this.form.changed(); });
    this.panes = new Map();
  }
  inputs() { return [this.select]; }
  render() {
    const body = el("div", { class: "group-body" });
    const selField = el("div", { class: "field", "data-path": `${this.path}.${this.union.prop}` },
      el("label", { for: this.id }, el("span", { class: "label-main", text: describeField(this.union.prop, {}).label })),
      el("div", { class: "control" }, this.select));
    body.append(selField);
    for (const v of this.union.variants) {
      const obj = new ObjectField(this.form, this.path, this.name, v.schema, true, { omit: [this.union.prop], title: `${v.value} parameters` });
      this.panes.set(JSON.stringify(v.value), obj);
      body.append(obj.render());
    }
    const title = GROUP_TITLES[this.name] || this.info.label;
    this.root = el("fieldset", { class: "group", "data-path": this.path }, el("legend", { text: title }), this.errorEl, body);
    return this.root;
  }
  show(value) {
    this.current = JSON.stringify(value);
    this.select.value = this.current;
    for (const [k, pane] of this.panes) pane.root.hidden = k !== this.current;
  }
  set(v) {
    const value = v && typeof v === "object" ? v : (this.defaultValue || {});
    const disc = value[this.union.prop] ?? this.union.variants[0].value;
    this.show(disc);
    for (const [k, pane] of this.panes) pane.set(k === this.current ? value : {});
  }
  get() { return { [this.union.prop]: JSON.parse(this.current), ...this.panes.get(this.current).get() }; }
  fields() { return [this, ...this.panes.get(this.current).fields()]; }
  validate() { this.showError(null); return this.panes.get(this.current).validate(); }
}

/**
 * Parameters whose model a sibling enum picks (a formation job's ``params`` for its ``law``):
 * the schema lists the models as ``anyOf``; each enum value names one by its title
 * ("pco" -> "PcoParams"). Shows the chosen law's fields and follows the selector.
 */
class SelectedUnionField extends Field {
  constructor(form, path, name, schema, required, selector, variants) {
    super(form, path, name, schema, required);
    this.selector = selector;
    this.variants = variants;  // Map value -> schema
    this.panes = new Map();
  }
  render() {
    const body = el("div", { class: "group-body" });
    for (const [value, schema] of this.variants) {
      const pane = new ObjectField(this.form, this.path, this.name, schema, false,
        { title: `${this.selector.info.label} ${value}: ${schema.description || "parameters"}` });
      this.panes.set(value, pane);
      body.append(pane.render());
    }
    this.root = el("div", { class: "selected-union", "data-path": this.path }, this.errorEl, body);
    this.selector.input.addEventListener("change", () => this.show());
    return this.root;
  }
  current() { return this.panes.get(this.selector.get()) || this.panes.values().next().value; }
  show() { const cur = this.current(); for (const pane of this.panes.values()) pane.root.hidden = pane !== cur; }
  set(v) {
    this.show();
    for (const pane of this.panes.values()) pane.set(pane === this.current() && v ? v : {});
  }
  get() { return this.current().get(); }
  fields() { return [this, ...this.current().fields()]; }
  validate() { this.showError(null); return this.current().validate(); }
}

/** The whole editor: a kind selector and one group per block of the chosen kind's spec. */
export class SpecForm {
  /**
   * choices: {"propulsion.thruster": {choices: [{value, label, title}], describe(value)}} draws those
   * string fields as selects; couple(form): called after every set() and change, to keep fields
   * that depend on each other consistent (see propulsion_editor.js).
   */
  constructor(container, rootSchema, { onChange, choices = {}, couple = null } = {}) {
    this.container = container;
    this.rootSchema = rootSchema;
    this.resolver = new SchemaResolver(rootSchema);
    this.onChange = onChange || (() => {});
    this.choices = choices;
    this.couple = couple;
    this.kinds = this.kindSchemas(rootSchema);
    this.generalErrors = el("div", { class: "form-errors", role: "alert", "aria-live": "polite" });
  }

  kindSchemas(root) {
    const out = new Map();
    const mapping = root.discriminator?.mapping;
    if (mapping) {
      for (const [kind, ref] of Object.entries(mapping)) out.set(kind, this.resolver.resolve({ $ref: ref }));
    } else {
      const options = root.oneOf || root.anyOf || [root];
      for (const o of options) {
        const s = this.resolver.resolve(o);
        const k = s.properties?.kind;
        out.set(k?.const ?? k?.default ?? k?.enum?.[0] ?? "job", s);
      }
    }
    return out;
  }

  makeField(path, name, node, required) {
    const { inner, nullable } = this.resolver.unwrapNullable(node);
    const s = this.resolver.resolve(inner);
    const union = !nullable && (s.oneOf || s.anyOf) ? this.resolver.unionVariants(s) : null;
    if (union) return new UnionField(this, path, name, s, required, union);
    if (s.const !== undefined) return new ConstField(this, path, name, s, required);
    if (s.enum) return new EnumField(this, path, name, { ...s, "x-null-label": node["x-null-label"] }, required, nullable);
    if (s.type === "object" || s.properties) {
      return nullable ? new NullableObjectField(this, path, name, s, required)
        : new ObjectField(this, path, name, s, required, { title: GROUP_TITLES[name] });
    }
    if (s.type === "number" || s.type === "integer") return new NumberField(this, path, name, s, required, nullable);
    if (s.type === "boolean") return new BoolField(this, path, name, s, required);
    if (s.type === "string" && this.choices[path]) return new ChoiceField(this, path, name, s, required, this.choices[path]);
    if (s.type === "string") return new TextField(this, path, name, s, required, nullable);
    if (s.type === "array") {
      const item = this.resolver.resolve(s.items || {});
      if ((item.type === "number" || item.type === "integer") && s.minItems && s.minItems === s.maxItems && s.minItems <= 4) return new VectorField(this, path, name, s, required);
      if (item.type === "number" || item.type === "integer") return new NumberListField(this, path, name, s, required);
    }
    return new JsonField(this, path, name, s, required);
  }

  /** For an ``anyOf`` of object models with no discriminator, the already-drawn sibling enum whose
   * values name the models by title ("pco" -> "PcoParams"), or null. */
  siblingSelectedVariants(props, name, drawn) {
    const node = props[name];
    const options = (node.anyOf || node.oneOf || []).filter((o) => o.type !== "null");
    if (options.length < 2 || node.discriminator) return null;
    const models = options.map((o) => this.resolver.resolve(o));
    if (!models.every((m) => m.properties && m.title)) return null;
    const pascal = (v) => String(v).split(/[^a-zA-Z0-9]+/).filter(Boolean).map((w) => w[0].toUpperCase() + w.slice(1)).join("");
    for (const [sibling, field] of drawn) {
      if (!(field instanceof EnumField)) continue;
      const variants = new Map();
      for (const value of field.schema.enum) {
        const match = models.filter((m) => m.title.startsWith(pascal(value)) && /^[A-Z]?[a-z]*$/.test(m.title.slice(pascal(value).length)));
        if (match.length !== 1) { variants.clear(); break; }
        variants.set(value, match[0]);
      }
      if (variants.size === field.schema.enum.length) return { selector: field, variants, sibling };
    }
    return null;
  }

  /** Draws the form for ``kind``; keeps whatever of ``spec`` that kind has fields for. */
  render(kind, spec = {}) {
    this.kind = kind;
    const schema = this.kinds.get(kind);
    const props = schema.properties || {};
    const required = new Set(schema.required || []);
    this.container.replaceChildren();
    this.groups = [];
    this.container.append(this.generalErrors);
    const scalars = Object.keys(props).filter((n) => n !== "kind" && !this.isBlock(props[n]) && !OPTIONAL_GROUPS[n]);
    const scenario = new ObjectField(this, "", "scenario", { properties: Object.fromEntries(scalars.map((n) => [n, props[n]])), required: [...required] },
      true, { title: kind === "formation" ? "Scenario" : "Scenario and output" });
    this.container.append(scenario.render());
    this.groups.push(scenario);
    for (const name of Object.keys(props)) {
      if (name === "kind" || scalars.includes(name)) continue;
      const field = this.makeField(name, name, props[name], required.has(name));
      if (field instanceof ObjectField) {
        field.title = GROUP_TITLES[name] || field.info.label;
        field.collapsible = true;
        field.open = !ADVANCED_GROUPS.has(name);
      }
      if (field instanceof NullableObjectField && OPTIONAL_GROUPS[name]) {
        this.container.append(field.renderGroup(...OPTIONAL_GROUPS[name]));
        this.groups.push(field);
        continue;
      }
      this.container.append(field.render());
      this.groups.push(field);
    }
    this.set(spec);
  }

  isBlock(node) {
    const { inner, nullable } = this.resolver.unwrapNullable(node);
    const s = this.resolver.resolve(inner);
    return !nullable && (s.type === "object" || Boolean(s.properties) || Boolean(this.resolver.unionVariants(s)));
  }

  set(spec) {
    const value = { ...(spec || {}) };
    delete value.kind;
    const [scenario, ...blocks] = this.groups;
    for (const f of this.allFields()) if (f.suppressed) f.suppress(false, "", { restore: false });  // the new spec decides
    scenario.set(value);
    const blockNames = new Set(blocks.map((b) => b.name));
    // Unknown top-level keys sit with the scenario block so they are sent and named by the server.
    for (const k of Object.keys(scenario.extra)) if (blockNames.has(k)) delete scenario.extra[k];
    for (const block of blocks) block.set(value[block.name]);
    this.clearErrors();
    this.couple?.(this);
  }

  /** The field at dotted ``path`` (e.g. "propulsion.thruster"), or null. */
  field(path) {
    const fields = this.allFields();
    return fields.find((f) => f.path === path && !(f instanceof ObjectField)) || fields.find((f) => f.path === path) || null;
  }

  /** The on/off block (``X | None``) at ``path``, or null. */
  optionalBlock(path) {
    const find = (f) => (f instanceof NullableObjectField && f.path === path ? f : null);
    const walk = (f) => find(f) || (f.children ? [...f.children.values()].map(walk).find(Boolean) : null)
      || (f instanceof NullableObjectField ? walk(f.inner) : null);
    return this.groups.map(walk).find(Boolean) || null;
  }

  /** The spec as the form holds it (bad values included, so the server can name them too). */
  get() {
    const out = { kind: this.kind };
    for (const g of this.groups) {
      const v = g.get();
      if (g.name === "scenario") Object.assign(out, v);
      else if (v !== undefined) out[g.name] = v;
    }
    return out;
  }

  /** Checks every field; returns the errors and shows each at its field. */
  validate() {
    this.generalErrors.replaceChildren();
    const errors = this.groups.flatMap((g) => g.validate());
    if (errors.length) this.showGeneral(`${errors.length} field${errors.length > 1 ? "s need" : " needs"} attention before running.`, errors);
    return errors;
  }

  clearErrors() {
    this.generalErrors.replaceChildren();
    for (const g of this.groups) for (const f of g.fields()) f.showError(null);
  }

  allFields() { return this.groups.flatMap((g) => g.fields()); }

  /** The field a server error's dotted ``loc`` names (longest matching prefix). */
  fieldFor(loc) {
    const path = String(loc).replace(/\[\d+\]/g, "");
    const byPath = new Map();
    for (const f of this.allFields()) if (!byPath.has(f.path) || f instanceof ObjectField === false) byPath.set(f.path, f);
    const parts = path.split(".");
    for (let n = parts.length; n > 0; n--) {
      const f = byPath.get(parts.slice(0, n).join("."));
      if (f) return f;
    }
    return null;
  }

  /** Shows the service's 422 errors at the fields their ``loc`` names (``focus``: move to the first). */
  showServerErrors(errors, { focus = true } = {}) {
    this.clearErrors();
    const unplaced = [];
    const placed = [];
    for (const e of errors) {
      const field = this.fieldFor(e.loc);
      const msg = `${e.msg}${e.value !== undefined && e.value !== null && typeof e.value !== "object" ? ` (got ${JSON.stringify(e.value)})` : ""}`;
      if (field && field.path !== "") {
        const previous = field.errorEl.textContent;
        field.showError(previous ? `${previous}; ${msg}` : msg);
        placed.push({ path: e.loc, msg, field });
      } else {
        unplaced.push({ path: e.loc, msg });
      }
    }
    this.showGeneral(`The service refused the spec (${errors.length} error${errors.length > 1 ? "s" : ""}).`, [...placed, ...unplaced]);
    if (focus) placed[0]?.field.focus();
    return { placed, unplaced };
  }

  showGeneral(title, errors) {
    const list = el("ul", {}, errors.map((e) => el("li", {},
      el("button", { type: "button", class: "link", onclick: () => e.field?.focus(), disabled: e.field ? null : true, text: e.path || "(spec)" }),
      document.createTextNode(`: ${e.msg}`))));
    this.generalErrors.replaceChildren(el("strong", { text: title }), list);
  }

  changed() { this.couple?.(this); this.onChange(); }

  /** Dotted paths of the numeric fields (sweep parameters). */
  numericPaths() {
    return this.allFields().filter((f) => f instanceof NumberField).map((f) => ({ path: f.path, label: `${f.path}${f.info.unit ? ` [${f.info.unit}]` : ""}` }));
  }
}

export { el };
