// A sweep's results table as a map on the floor: which value a cell shows, its colour, and
// the quads (one per target, in the robot root frame W, as the server's rows give x, y, z).
import { valueRange, viridis } from './colormap.js';

// What a cell can be coloured by. better: which end of the range is good (drawn bright).
export const SWEEP_COLUMNS = {
  margin: { label: 'margin to the limits (1 − ×limit)', unit: '', better: 'high' },
  sim_landing_error: { label: 'simulated landing error [m]', unit: 'm', better: 'low' },
  mc_p90_error: { label: 'Monte Carlo p90 landing error [m]', unit: 'm', better: 'low' },
};

export const NO_PLAN_RGB = [0.6, 0.6, 0.6];  // grey: no trajectory, or no value in this column
export const BALL_RADIUS_M = 0.0285;  // the simulation's default ball: a target's z is the ball centre on the floor
const LIFT_M = 0.004;  // above the ground grid (1 mm) and the target ring (2 mm): no z-fighting

// The value a row shows in `column`, or null (drawn grey): a row without a plan has none.
export function cellValue(row, column) {
  if (!SWEEP_COLUMNS[column]) throw new Error(`unknown sweep column '${column}'`);
  if (!row || row.status !== 'ok') return null;
  const v = row[column];
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

// rows -> {values, range, colors: [[r, g, b] in 0..1] per row}; viridis over the finite
// values, flipped for the columns where low is good, so bright is always good.
export function sweepColors(rows, column) {
  const values = rows.map((r) => cellValue(r, column));
  const range = valueRange(values.map((v) => (v === null ? NaN : v)));
  const span = range.max - range.min;
  const flip = SWEEP_COLUMNS[column].better === 'low';
  const colors = values.map((v) => {
    if (v === null) return NO_PLAN_RGB;
    const t = span > 0 ? (v - range.min) / span : 0.5;
    return viridis(flip ? 1 - t : t);
  });
  return { values, range, colors, flip };
}

// Spacing of sorted distinct coordinates: the smallest gap (null when there is one value).
function step(values) {
  const s = [...new Set(values.filter(Number.isFinite))].sort((a, b) => a - b);
  let best = null;
  for (let i = 1; i < s.length; ++i) {
    const d = s[i] - s[i - 1];
    if (d > 1e-9 && (best === null || d < best)) best = d;
  }
  return best;
}

// Cell size [dx, dy]: the grid's spacing along each axis; an axis with one value takes the
// other's, and a single target 0.25 m (the size of a marked floor target, a little more).
export function cellSize(rows) {
  const dx = step(rows.map((r) => r.x));
  const dy = step(rows.map((r) => r.y));
  const fallback = 0.25;
  return [dx ?? dy ?? fallback, dy ?? dx ?? fallback];
}

// rows -> [{index, center: [x, y, z], size: [w, h]}]: the quad of each target, at the
// floor under it (its z less the ball radius), or at groundZ when the row has no z.
export function gridCells(rows, { groundZ = 0, gap = 0.08 } = {}) {
  const [dx, dy] = cellSize(rows);
  const w = dx * (1 - gap);
  const h = dy * (1 - gap);
  return rows.map((r) => {
    const floor = Number.isFinite(r.z) ? r.z - BALL_RADIUS_M : groundZ;
    return { index: r.index, center: [r.x, r.y, floor + LIFT_M], size: [w, h] };
  });
}

// cells -> Float32Array of 18 per cell: two triangles (counter-clockwise seen from +z),
// so triangle k belongs to cell floor(k / 2).
export function quadPositions(cells) {
  const out = new Float32Array(cells.length * 18);
  cells.forEach((c, i) => {
    const [x, y, z] = c.center;
    const hx = c.size[0] / 2;
    const hy = c.size[1] / 2;
    const v = [[x - hx, y - hy], [x + hx, y - hy], [x + hx, y + hy], [x - hx, y - hy], [x + hx, y + hy], [x - hx, y + hy]];
    v.forEach(([vx, vy], k) => out.set([vx, vy, z], 18 * i + 3 * k));
  });
  return out;
}

// colors ([r, g, b] per cell) -> Float32Array of 18 per cell, the same for the 6 vertices.
export function quadColors(colors) {
  const out = new Float32Array(colors.length * 18);
  colors.forEach((c, i) => { for (let k = 0; k < 6; ++k) out.set(c, 18 * i + 3 * k); });
  return out;
}

export const cellOfTriangle = (faceIndex) => Math.floor(faceIndex / 2);

// The numbers a hovered cell shows: [label, text] pairs.
export function cellSummary(row) {
  const n = (v, d = 3, unit = '') => (typeof v === 'number' && Number.isFinite(v) ? `${v.toFixed(d)}${unit}` : '–');
  const out = [
    ['target', `${n(row.x, 2)}, ${n(row.y, 2)} m`],
    ['plan', row.status === 'ok' ? (row.executable ? 'executable' : 'over the limits') : String(row.status ?? '–').replace(/_/g, ' ')],
  ];
  if (row.status === 'ok') {
    out.push(['×limit / margin', `${n(row.limit_ratio, 2)} / ${n(row.margin, 2)}${row.worst_joint ? ` (${row.worst_joint})` : ''}`]);
    out.push(['release', `${n(row.release_speed, 2, ' m/s')}, pitch ${n(row.pitch_deg, 1, '°')}`]);
  }
  if (row.sim_status) out.push(['simulation', row.sim_status === 'landed' ? `landed ${n(row.sim_landing_error, 3, ' m')} off` : row.sim_status.replace(/_/g, ' ')]);
  if (row.mc_runs) out.push(['Monte Carlo', `${row.mc_landed ?? 0}/${row.mc_runs} landed, p90 ${n(row.mc_p90_error, 3, ' m')}, within ${n(row.mc_within === null || row.mc_within === undefined ? null : 100 * row.mc_within, 0, ' %')}`]);
  if (row.why) out.push(['why', row.why]);
  return out;
}

// "x", "x[2]", "x.2" (the server's names for the grid) -> the form's own input; a bare "x"
// goes where its message points ("n must be ...", "max must be ...", else min).
export function gridField(field, detail = '') {
  const m = /^(x|y)(?:\[(\d+)\]|\.(\d+))?$/.exec(String(field ?? ''));
  if (!m) return null;
  const part = m[2] ?? m[3];
  const d = String(detail ?? '');
  const i = part !== undefined ? Number(part) : /^n\b|\bn = |targets/.test(d) ? 2 : /^max\b/.test(d) ? 1 : 0;
  return `${m[1]}_${['min', 'max', 'n'][i] ?? 'n'}`;
}
