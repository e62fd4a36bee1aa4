// The plan's feasibility report as table rows: per joint, peak / limit and whether the
// limit holds, for velocity, acceleration and torque. A limit of 0 means "unknown".

export const QUANTITIES = [
  { key: 'velocity', label: 'velocity', unit: 'rad/s' },
  { key: 'acceleration', label: 'acceleration', unit: 'rad/s²' },
  { key: 'torque', label: 'torque', unit: 'N·m' },
];

// feasibility: [{joint, peak_velocity, max_velocity, velocity_ok, ...}] ->
// {rows: [{joint, ok, cells: [{key, peak, limit, ok, ratio, time}]}], violations}
export function feasibilityRows(feasibility) {
  const rows = [];
  let violations = 0;
  for (const f of feasibility ?? []) {
    const cells = QUANTITIES.map(({ key }) => {
      const peak = Number(f[`peak_${key}`]);
      const limit = Number(f[`max_${key}`]);
      const known = Number.isFinite(limit) && limit > 0;
      const ok = f[`${key}_ok`] !== false;
      if (!ok) ++violations;
      return {
        key,
        peak,
        limit: known ? limit : null,
        ok,
        ratio: known && Number.isFinite(peak) ? peak / limit : null,
        time: Number.isFinite(f[`peak_${key}_time`]) ? f[`peak_${key}_time`] : null,
      };
    });
    rows.push({ joint: f.joint ?? f.name, ok: cells.every((c) => c.ok), cells });
  }
  return { rows, violations };
}

// Splits a trajectory's rows into runs of one phase: [{phase, from, to}] (indices, inclusive),
// where consecutive runs share their boundary row so the drawn path has no gap.
export function phaseRuns(phases) {
  const runs = [];
  for (let i = 0; i < phases.length; ++i) {
    const last = runs[runs.length - 1];
    if (last && last.phase === phases[i]) last.to = i;
    else {
      if (last) last.to = i;  // the previous run ends on this run's first sample
      runs.push({ phase: phases[i], from: i, to: i });
    }
  }
  return runs;
}

export const PHASE_COLORS = { setup: '#3b82f6', velocity: '#ef4444', stop: '#22c55e' };

// How far a planned landing may lie from the target and still hit it: the target's drawn
// radius (10 cm, the ring in the viewer).
export const TARGET_RADIUS_M = 0.1;

const QUANTITY_LABEL = Object.fromEntries(QUANTITIES.map((q) => [q.key, q.label]));

// Rows with their worst ratio to a limit, sorted worst-first (unknown limits last).
// Each row: {joint, ok, cells, worst: {key, ratio, time} | null}.
export function limitTable(feasibility) {
  const { rows, violations } = feasibilityRows(feasibility);
  for (const r of rows) {
    r.worst = null;
    for (const c of r.cells) if (c.ratio !== null && (r.worst === null || c.ratio > r.worst.ratio)) r.worst = c;
  }
  const key = (r) => (r.worst ? r.worst.ratio : -1);
  rows.sort((a, b) => key(b) - key(a) || String(a.joint).localeCompare(String(b.joint)));
  return { rows, violations };
}

// "283×" / "1.4×" / "0.52×"
export function formatRatio(r) {
  if (r === null || r === undefined || !Number.isFinite(r)) return '–';
  if (r >= 100) return `${Math.round(r)}×`;
  if (r >= 10) return `${r.toFixed(1)}×`;
  return `${r.toFixed(2)}×`;
}

// The plan in plain words: {state, text}. state is 'executable', 'infeasible' or the
// planner's own status when it found no plan. Reads the planner's own verdict
// (`executable`, `why`) when the plan carries one, else derives it from the limits and
// the planned landing miss; extra or missing fields are tolerated.
export function planVerdict(plan) {
  if (!plan || typeof plan !== 'object') return { state: 'error', text: 'no plan' };
  if (plan.status !== 'ok') {
    const rejected = Object.entries(plan.rejected ?? {}).filter(([, n]) => Number(n) > 0)
      .sort((a, b) => b[1] - a[1]).map(([k, n]) => `${String(k).replace(/_/g, ' ')} ${n}`);
    const why = typeof plan.why === 'string' && plan.why ? plan.why
      : typeof plan.message === 'string' && plan.message ? plan.message
        : rejected.length ? `candidates rejected: ${rejected.join(', ')}` : '';
    return { state: String(plan.status ?? 'error'), text: `no plan (${String(plan.status ?? 'error').replace(/_/g, ' ')})${why ? `: ${why}` : ''}` };
  }
  const reasons = [];
  const { rows, violations } = limitTable(plan.feasibility);
  if (violations > 0) {
    const worst = rows[0]?.worst;
    const head = worst && worst.ratio > 1
      ? `${rows[0].joint} ${QUANTITY_LABEL[worst.key]} ${formatRatio(worst.ratio)} its limit`
      : 'joint limits exceeded';
    reasons.push(violations > 1 ? `${head} (${violations} limits exceeded)` : head);
  }
  const miss = Number(plan.landing_miss_m);
  if (Number.isFinite(miss) && miss > TARGET_RADIUS_M) reasons.push(`the planned release lands ${miss.toFixed(2)} m from the target`);
  let executable;
  if (typeof plan.executable === 'boolean') executable = plan.executable;
  else executable = reasons.length === 0 && plan.feasible !== false;
  const why = typeof plan.why === 'string' && plan.why ? plan.why
    : Array.isArray(plan.why) && plan.why.length ? plan.why.join('; ') : reasons.join('; ');
  if (executable) return { state: 'executable', text: `executable${reasons.length ? ` (note: ${reasons.join('; ')})` : ': every known limit holds'}` };
  return { state: 'infeasible', text: `infeasible: ${why || 'the planner marked it not executable'}` };
}
