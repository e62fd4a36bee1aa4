// Errors from the API are JSON {error, detail, field}. These helpers turn a response
// into an ApiError and find the form field the message belongs next to.

export class ApiError extends Error {
  constructor({ status = 0, error = 'error', detail = '', field = null } = {}) {
    super(detail || error || `HTTP ${status}`);
    this.name = 'ApiError';
    this.status = status;
    this.error = error;
    this.detail = detail;
    this.field = field || null;
  }
}

// Builds an ApiError from a status and the body text, whatever the body holds.
export function parseErrorBody(status, text) {
  let body = null;
  try {
    body = JSON.parse(text);
  } catch {
    body = null;
  }
  if (body && typeof body === 'object' && !Array.isArray(body)) {
    return new ApiError({
      status,
      error: typeof body.error === 'string' ? body.error : `http_${status}`,
      detail: typeof body.detail === 'string' ? body.detail : String(text || '').slice(0, 300),
      field: typeof body.field === 'string' && body.field ? body.field : null,
    });
  }
  const snippet = String(text || '').trim().slice(0, 300);
  return new ApiError({ status, error: `http_${status}`, detail: snippet || `HTTP ${status}` });
}

// Splits "request.ik.gain" / "q.RSP" / "target[1]" into ["request", "ik", "gain"].
export function fieldPath(field) {
  if (!field) return [];
  return String(field)
    .replace(/\[(\d+)\]/g, '.$1')
    .split('.')
    .filter((s) => s !== '');
}

// The form field an error belongs to: `available` holds the names the form knows
// ("samples", "ik.gain", "q.RSP"). A leading "request.", "options." or "body." (the
// envelope of the body) is dropped first, then the longest known prefix wins:
// "options.dt" goes to "dt", "ik.gain.x" to "ik.gain", "target.1" to "target". Only when
// the stripped path matches nothing is the envelope itself tried ("options" for an
// unknown option). null when nothing matches.
export function matchField(available, field) {
  const path = fieldPath(field);
  if (path.length === 0) return null;
  const known = new Set(available);
  const candidates = [];
  if (path.length > 1 && ['request', 'options', 'body'].includes(path[0])) candidates.push(path.slice(1));
  candidates.push(path);
  for (const p of candidates) {
    for (let n = p.length; n > 0; --n) {
      const name = p.slice(0, n).join('.');
      if (known.has(name)) return name;
    }
  }
  return null;
}

// One line for a message area: "samples: must be at least 1".
export function describeError(e) {
  if (e instanceof ApiError) {
    const where = e.field ? `${e.field}: ` : '';
    return `${where}${e.detail || e.error}`;
  }
  if (e && e.name === 'AbortError') return 'cancelled';
  if (e instanceof TypeError) return `network error: ${e.message} (is the server running?)`;
  return String((e && e.message) || e);
}
