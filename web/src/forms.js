// Form values <-> API request bodies. A form is a list of field specs:
//   {name: 'ik.gain', label, type: 'number'|'integer'|'text'|'select'|'checkbox'|'vec3', options, ...}
// Dotted names nest ("ik.gain" -> {ik: {gain}}). Empty optional inputs are left out, so
// the server's defaults apply. Bad input throws a FieldError naming the field.

export class FieldError extends Error {
  constructor(field, message) {
    super(message);
    this.name = 'FieldError';
    this.field = field;
    this.detail = message;
  }
}

export function setPath(obj, name, value) {
  const parts = name.split('.');
  let o = obj;
  for (let i = 0; i < parts.length - 1; ++i) {
    if (typeof o[parts[i]] !== 'object' || o[parts[i]] === null) o[parts[i]] = {};
    o = o[parts[i]];
  }
  o[parts[parts.length - 1]] = value;
  return obj;
}

export function getPath(obj, name) {
  let o = obj;
  for (const p of name.split('.')) {
    if (o === null || typeof o !== 'object') return undefined;
    o = o[p];
  }
  return o;
}

// "3, 0, -1.04" or "3 0 -1.04" -> [3, 0, -1.04].
export function parseVec3(text, field) {
  const parts = String(text).trim().split(/[\s,;]+/).filter(Boolean);
  const v = parts.map(Number);
  if (v.length !== 3 || v.some((x) => !Number.isFinite(x)))
    throw new FieldError(field, 'must be three numbers x, y, z (metres)');
  return v;
}

export function formatVec3(v) {
  return Array.isArray(v) ? v.map((x) => String(+Number(x).toFixed(6))).join(', ') : '';
}

// One raw input value (string, or boolean for checkboxes) -> the JSON value, or
// undefined to leave the field out.
export function parseField(spec, raw) {
  if (spec.type === 'checkbox') return Boolean(raw);
  const text = raw === undefined || raw === null ? '' : String(raw).trim();
  if (text === '') {
    if (spec.required) throw new FieldError(spec.name, 'is required');
    return undefined;
  }
  switch (spec.type) {
    case 'number': {
      const v = Number(text);
      if (!Number.isFinite(v)) throw new FieldError(spec.name, 'must be a number');
      return v;
    }
    case 'integer': {
      const v = Number(text);
      if (!Number.isInteger(v)) throw new FieldError(spec.name, 'must be a whole number');
      return v;
    }
    case 'vec3': return parseVec3(text, spec.name);
    default: return text;
  }
}

// specs + {name: raw} -> nested request body.
export function collect(specs, raws) {
  const out = {};
  for (const spec of specs) {
    if (spec.skip) continue;
    const v = parseField(spec, raws[spec.name]);
    if (v !== undefined) setPath(out, spec.name, v);
  }
  return out;
}

// A request object -> {name: raw string/boolean} for filling the form.
export function flatten(specs, request) {
  const out = {};
  for (const spec of specs) {
    const v = getPath(request ?? {}, spec.name);
    if (v === undefined) continue;
    if (spec.type === 'checkbox') out[spec.name] = Boolean(v);
    else if (spec.type === 'vec3') out[spec.name] = v === null ? '' : formatVec3(v);
    else out[spec.name] = v === null ? '' : String(v);
  }
  return out;
}
