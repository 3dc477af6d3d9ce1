// A filter for the preset picker: a search box above it keeps the presets whose name, title or
// source (thesis §/Fig, paper §/eq) match every typed word; Enter loads the first match.

import { el } from "./schema_form.js";

/** Adds the filter box before ``select`` (the grouped preset picker); ``presets``: GET /api/presets. */
export function attachPresetSearch(select, presets) {
  const byName = new Map(presets.map((p) => [p.name, p]));
  const input = el("input", {
    type: "search", id: "preset-search", class: "grow", autocomplete: "off",
    placeholder: "Filter presets (e.g. 5.22, PCO, NEXT, paper)", "aria-label": "Filter the presets", "aria-controls": "preset-select",
  });
  const count = el("span", { class: "preset-count", id: "preset-count", role: "status", "aria-live": "polite" });
  select.closest(".row").before(el("div", { class: "row preset-search-row" }, input, count));

  const matches = (option, words) => {
    const p = byName.get(option.value);
    const text = `${option.value} ${option.textContent} ${p?.title || ""} ${p?.source || ""} ${p?.kind || ""}`.toLowerCase();
    return words.every((w) => text.includes(w));
  };
  const apply = () => {
    const words = input.value.trim().toLowerCase().split(/\s+/).filter(Boolean);
    let shown = 0;
    for (const option of select.querySelectorAll("option[value]:not([value=''])")) {
      option.hidden = words.length > 0 && !matches(option, words);
      if (!option.hidden) shown++;
    }
    for (const group of select.querySelectorAll("optgroup")) group.hidden = ![...group.children].some((o) => !o.hidden);
    count.textContent = words.length ? `${shown} of ${byName.size}` : "";
    return select.querySelector("option[value]:not([value='']):not([hidden])");
  };
  input.addEventListener("input", apply);
  input.addEventListener("keydown", (ev) => {
    if (ev.key === "Escape") { input.value = ""; apply(); }
    if (ev.key !== "Enter") return;
    ev.preventDefault();
    const first = apply();
    if (first) { select.value = first.value; select.dispatchEvent(new Event("change")); }
  });
  return input;
}
