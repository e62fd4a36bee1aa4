// Number and time formatting for the panels.

export function formatEta(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds) || seconds < 0) return '–';
  if (seconds < 1) return '< 1 s';
  if (seconds < 60) return `${Math.round(seconds)} s`;
  const m = Math.floor(seconds / 60);
  const s = Math.round(seconds - 60 * m);
  if (m < 60) return `${m} min ${String(s).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

export function formatNumber(x, digits = 3) {
  if (x === null || x === undefined) return '–';
  const v = Number(x);
  if (!Number.isFinite(v)) return String(x);
  if (v !== 0 && (Math.abs(v) >= 1e5 || Math.abs(v) < 10 ** -digits)) return v.toExponential(Math.max(1, digits - 1));
  return v.toFixed(digits);
}

export function formatPercent(fraction) {
  const v = Number(fraction);
  if (!Number.isFinite(v)) return '–';
  return `${Math.round(Math.min(1, Math.max(0, v)) * 100)} %`;
}

export function formatCount(n) {
  return Number(n).toLocaleString('en-US');
}

export const degToRad = (d) => (Number(d) * Math.PI) / 180;
export const radToDeg = (r) => (Number(r) * 180) / Math.PI;
