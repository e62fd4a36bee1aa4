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
