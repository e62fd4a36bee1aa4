// Small DOM helpers: element creation, forms from field specs, errors next to fields.
import { describeError, matchField } from './errors.js';
import { collect, FieldError, flatten } from './forms.js';

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs ?? {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('on') && typeof v === 'function') e.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(e.dataset, v);
    else if (v === true) e.setAttribute(k, '');
    else e.setAttribute(k, String(v));
  }
  for (const c of children.flat()) if (c !== null && c !== undefined && c !== false) e.append(c instanceof Node ? c : String(c));
  return e;
}

export const $ = (sel, root = document) => root.querySelector(sel);

// A form built from specs (see forms.js) with an error slot under every field and one
// for the form as a whole.
export class SpecForm {
  constructor(specs, { id } = {}) {
    this.specs = specs;
    this.inputs = new Map();
    this.errors = new Map();
    this.element = el('div', { class: 'spec-form', id });
    const prefix = (id ?? 'form').replace(/[^A-Za-z0-9_-]/g, '-');
    for (const spec of specs) {
      const input = this.makeInput(spec);
      this.inputs.set(spec.name, input);
      // aria-describedby points at the error slot, so a screen reader reads the message
      // with the field once it is marked aria-invalid.
      const errId = `${prefix}-${spec.name.replace(/[^A-Za-z0-9_-]/g, '-')}-error`;
      input.setAttribute('aria-describedby', errId);
      const err = el('div', { class: 'field-error', role: 'alert', id: errId, dataset: { for: spec.name } });
      this.errors.set(spec.name, err);
      const label = el('label', { class: `field field-${spec.type}`, title: spec.help },
        el('span', { class: 'field-label', text: spec.label ?? spec.name }), input);
      this.element.append(el('div', { class: 'field-row', dataset: { field: spec.name } }, label, err));
    }
    this.formError = el('div', { class: 'form-error', role: 'alert' });
    this.element.append(this.formError);
  }

  makeInput(spec) {
    const common = { name: spec.name, id: spec.id, dataset: { field: spec.name } };
    if (spec.type === 'select') {
      return el('select', common, ...(spec.options ?? []).map((o) =>
        el('option', { value: o.value ?? o, text: o.label ?? o.value ?? o })));
    }
    if (spec.type === 'checkbox') return el('input', { ...common, type: 'checkbox' });
    const type = spec.type === 'number' || spec.type === 'integer' ? 'number' : 'text';
    return el('input', { ...common, type, step: spec.step ?? (spec.type === 'integer' ? 1 : 'any'), min: spec.min,
      max: spec.max, placeholder: spec.placeholder ?? '' });
  }

  raw() {
    const out = {};
    for (const [name, input] of this.inputs) out[name] = input.type === 'checkbox' ? input.checked : input.value;
    return out;
  }

  // The request body; a FieldError for bad input is shown and rethrown. A number input
  // the browser could not parse ("1e") reads as '' with validity.badInput: an error, not
  // an empty field that would quietly run the server's default.
  value() {
    this.clearErrors();
    try {
      for (const [name, input] of this.inputs)
        if (input.validity?.badInput) throw new FieldError(name, 'is not a number');
      return collect(this.specs, this.raw());
    } catch (e) {
      this.showError(e);
      throw e;
    }
  }

  fill(request) {
    for (const [name, v] of Object.entries(flatten(this.specs, request))) {
      const input = this.inputs.get(name);
      if (!input) continue;
      if (input.type === 'checkbox') input.checked = Boolean(v);
      else input.value = v;
    }
  }

  setOptions(name, options, keep = true) {
    const sel = this.inputs.get(name);
    const old = sel.value;
    sel.replaceChildren(...options.map((o) => el('option', { value: o.value ?? o, text: o.label ?? o.value ?? o })));
    if (keep && [...sel.options].some((o) => o.value === old)) sel.value = old;
  }

  clearErrors() {
    for (const [, e] of this.errors) e.textContent = '';
    for (const [, i] of this.inputs) {
      i.classList.remove('invalid');
      i.removeAttribute('aria-invalid');
    }
    this.formError.textContent = '';
  }

  // Puts an API (or client) error next to its field (marked invalid), or under the form.
  // Returns the matched name: one of this form's inputs, one of `extraFields` (the caller
  // places those), or null.
  showError(err, extraFields = []) {
    const name = err && err.field ? matchField([...this.inputs.keys(), ...extraFields], err.field) : null;
    if (name && this.errors.has(name)) {
      this.errors.get(name).textContent = err.detail || describeError(err);
      const input = this.inputs.get(name);
      input.classList.add('invalid');
      input.setAttribute('aria-invalid', 'true');
    } else if (!name || !extraFields.includes(name)) {
      this.formError.textContent = describeError(err);
    }
    return name;
  }
}

// Triggers a browser download of a Blob or URL.
export function download(urlOrBlob, filename) {
  const url = typeof urlOrBlob === 'string' ? urlOrBlob : URL.createObjectURL(urlOrBlob);
  const a = el('a', { href: url, download: filename, style: 'display:none' });
  document.body.append(a);
  a.click();
  a.remove();
  if (typeof urlOrBlob !== 'string') setTimeout(() => URL.revokeObjectURL(url), 10000);
}
