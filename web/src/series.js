// Simulation series -> plot data (pure). Four plots per joint, the paper's Fig. 6:
// position, velocity, acceleration and torque, commanded against measured, with limits.

export const PLOTS = [
  { key: 'position', title: 'position [rad]', cmd: 'q_cmd', meas: 'q', limits: (l) => [l.lower, l.upper] },
  { key: 'velocity', title: 'velocity [rad/s]', cmd: 'qd_cmd', meas: 'qd', limits: (l) => sym(l.max_velocity) },
  { key: 'acceleration', title: 'acceleration [rad/s²]', cmd: 'qdd_cmd', meas: 'qdd', limits: (l) => sym(l.max_acceleration) },
  { key: 'torque', title: 'torque [N·m]', cmd: 'tau_demand', meas: 'tau', limits: (l) => sym(l.max_torque),
    labels: ['demanded', 'applied'] },
];

function sym(v) {
  const x = Number(v);
  return Number.isFinite(x) && x > 0 ? [-x, x] : [null, null];
}

const num = (v) => (v === null || v === undefined || !Number.isFinite(Number(v)) ? null : Number(v));

// Limits for one joint from whatever knows them: the series' own limits
// ({lower, upper, velocity, acceleration, torque}), the plan's feasibility row and the
// robot's joint list; earlier sources win, 0 and null mean unknown.
export function jointLimits(...sources) {
  const out = { lower: null, upper: null, max_velocity: null, max_acceleration: null, max_torque: null };
  for (const s of sources) {
    if (!s) continue;
    const l = s.limits ?? {};
    const pick = {
      lower: l.lower ?? s.lower,
      upper: l.upper ?? s.upper,
      max_velocity: l.velocity ?? s.max_velocity,
      max_acceleration: l.acceleration ?? s.max_acceleration,
      max_torque: l.torque ?? s.max_torque ?? s.max_effort,
    };
    for (const [k, v] of Object.entries(pick)) if (out[k] === null && num(v) !== null && num(v) !== 0) out[k] = num(v);
  }
  return out;
}

// uPlot data for one plot: [t, commanded, measured, lower, upper] (limits as constant series).
export function plotData(t, joint, plot, limits) {
  const [lo, hi] = plot.limits(limits);
  const n = t.length;
  const fill = (v) => (v === null ? new Array(n).fill(null) : new Array(n).fill(v));
  return [t, joint[plot.cmd] ?? fill(null), joint[plot.meas] ?? fill(null), fill(lo), fill(hi)];
}

// Torque events of one joint as [t_start, t_end] bands.
export function eventBands(events, joint) {
  return (events ?? []).filter((e) => e.joint === joint).map((e) => [Number(e.t_start), Number(e.t_end ?? e.t_start)]);
}

// Keeps every n-th sample of each array (for plotting long series).
export function decimate(arrays, every) {
  const k = Math.max(1, Math.trunc(every));
  if (k === 1) return arrays;
  return arrays.map((a) => a.filter((_, i) => i % k === 0));
}

// The server caps series and pose frames per request: on its 422 for "every" (detail
// "... (raise every to N)"), the decimation to ask for next; null for any other error.
export function nextEvery(err, every) {
  if (!err || err.status !== 422 || err.field !== 'every') return null;
  const m = /raise every to (\d+)/.exec(err.detail ?? '');
  const n = m ? Number(m[1]) : every * 10;
  return n > every ? n : every * 10;
}

// Tick labels short enough for the axis: 20000 -> "20k", 0.25 -> "0.25", 1.5e-4 -> "1.5e-4".
export function tickLabel(v) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '';
  const a = Math.abs(v);
  if (a === 0) return '0';
  if (a >= 1e6) return `${+(v / 1e6).toPrecision(3)}M`;
  if (a >= 1e4) return `${+(v / 1e3).toPrecision(3)}k`;
  if (a < 1e-3) return v.toExponential(1).replace('e-', 'e-').replace('.0e', 'e');
  return String(+v.toPrecision(4));
}

// The y range of a plot: the data's [min, max], always showing the limits [lo, hi]
// (null: unknown); with clipK, no further than clipK times the limit, so one spike
// cannot squash the limit lines onto zero.
export function clipRange(min, max, lo, hi, clipK = null) {
  let a = Number.isFinite(min) ? min : 0;
  let b = Number.isFinite(max) ? max : 0;
  const span = Math.max(Math.abs(lo ?? 0), Math.abs(hi ?? 0));
  if (clipK && span > 0) {
    a = Math.max(a, -clipK * span);
    b = Math.min(b, clipK * span);
  }
  if (lo !== null && lo !== undefined && Number.isFinite(lo)) a = Math.min(a, lo);
  if (hi !== null && hi !== undefined && Number.isFinite(hi)) b = Math.max(b, hi);
  const pad = (b - a) * 0.05 || Math.abs(a) * 0.1 || 1;
  return [a - pad, b + pad];
}
