// Form fields with their labels and error slots, reading a form into an API body, and drafts
// kept in sessionStorage so a reload or a failed request loses nothing typed.

import { h } from "./dom.js";

/**
 * One labelled field with the slot where the API's error about it appears.
 * `spec`: { name, label, type ("text", "number", "date", "textarea", "select"), options
 * ([[value, label]]), step, min, max, required, hint, idPrefix }.
 */
export function field(spec, value) {
  const id = `${spec.idPrefix || "f"}-${spec.name}`;
  const errorId = `${id}-error`;
  const common = { id, name: spec.name, required: spec.required, "aria-describedby": spec.hint ? `${id}-hint` : null };
  let input;
  if (spec.type === "textarea") {
    input = h("textarea", { ...common, rows: 3 });
    input.value = value ?? "";
  } else if (spec.type === "select") {
    input = h("select", common, spec.options.map(([v, label]) => h("option", { value: v, text: label })));
    input.value = value ?? spec.options[0][0];
  } else {
    input = h("input", { ...common, type: spec.type || "text", step: spec.step, min: spec.min, max: spec.max, inputmode: spec.type === "number" ? "decimal" : null, autocomplete: "off" });
    input.value = value ?? "";
  }
  return h(
    "div",
    { class: "field" },
    h("label", { for: id, text: spec.label }),
    spec.hint && h("span", { class: "hint", id: `${id}-hint`, text: spec.hint }),
    input,
    h("p", { class: "field-error", "data-error-for": spec.name, id: errorId, hidden: true }),
  );
}

/**
 * The body a form's fields make: numbers as numbers, empty fields as null (or left out with
 * `omitEmpty`, for a create), text trimmed. A number the browser cannot read is sent as the
 * text typed so the API names it, rather than silently dropped.
 */
export function readFields(form, specs, { omitEmpty = false } = {}) {
  const body = {};
  for (const spec of specs) {
    const raw = form.elements[spec.name].value.trim();
    if (raw === "") {
      if (!omitEmpty) body[spec.name] = null;
      continue;
    }
    if (spec.type === "number") {
      const number = Number(raw.replace(",", "."));
      body[spec.name] = Number.isFinite(number) ? number : raw;
    } else {
      body[spec.name] = raw;
    }
  }
  return body;
}

/** Keeps what is typed in `form` under `key` until `clear()`; restores it at once. */
export function keepDraft(form, key) {
  const storageKey = `exofit:draft:${key}`;
  const saved = sessionStorage.getItem(storageKey);
  if (saved) {
    try {
      for (const [name, value] of Object.entries(JSON.parse(saved))) {
        if (form.elements[name]) form.elements[name].value = value;
      }
    } catch {
      sessionStorage.removeItem(storageKey);
    }
  }
  form.addEventListener("input", () => {
    const values = {};
    for (const element of form.elements) if (element.name) values[element.name] = element.value;
    sessionStorage.setItem(storageKey, JSON.stringify(values));
  });
  return { clear: () => sessionStorage.removeItem(storageKey), restored: Boolean(saved) };
}
