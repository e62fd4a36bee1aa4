// URL building. Every URL is relative ("api/..." never "/api/..."), so the page works
// behind an SSH tunnel or a reverse proxy that serves it under a path prefix.

// "api/srm/x" from "srm/x", "/api/srm/x" or "api/srm/x".
export function apiPath(path) {
  let p = String(path).replace(/^\/+/, '');
  if (!p.startsWith('api/') && p !== 'api') p = `api/${p}`;
  return p;
}

// apiUrl('srm/abc/slice', {axis: 'y', min: -0.2}) -> "api/srm/abc/slice?axis=y&min=-0.2".
// null and undefined values are left out; a token goes in as access_token (for links
// and downloads that cannot send an Authorization header).
export function apiUrl(path, query = {}, token = '') {
  const params = new URLSearchParams();
  for (const [k, v] of Object.entries(query)) {
    if (v === undefined || v === null || v === '') continue;
    params.append(k, String(v));
  }
  if (token) params.append('access_token', token);
  const qs = params.toString();
  return qs ? `${apiPath(path)}?${qs}` : apiPath(path);
}

// The server writes its own links absolute ("/api/srm/x/points"); make them relative.
export function relativeLink(link) {
  if (typeof link !== 'string' || link === '') return '';
  return link.replace(/^\/+/, '');
}

// Reads a token from the page address (#token=... or ?token=...), if any.
export function tokenFromLocation(loc) {
  const from = (s) => new URLSearchParams(String(s || '').replace(/^[#?]/, '')).get('token') || '';
  return from(loc.hash) || from(loc.search);
}
