import { test } from 'node:test';
import assert from 'node:assert/strict';
import { viridis } from '../../src/colormap.js';
import { formatHashState, parseHashState } from '../../src/hash_state.js';
import {
  BALL_RADIUS_M, cellOfTriangle, cellSize, cellSummary, cellValue, gridCells, gridField, NO_PLAN_RGB,
  quadColors, quadPositions, sweepColors,
} from '../../src/sweep_map.js';

// A 2 x 2 grid as GET api/sweeps/{id}/results gives it: x [1.5, 2], y [-0.2, 0.2].
const row = (index, ix, iy, extra = {}) => ({
  index, ix, iy, x: [1.5, 2][ix], y: [-0.2, 0.2][iy], z: -1.046, status: 'ok', executable: true,
  limit_ratio: 0.5, margin: 0.5, sim_status: 'landed', sim_landing_error: 0.05, mc_runs: null, mc_p90_error: null, why: null, ...extra,
});
const ROWS = [
  row(0, 0, 0, { margin: 0.8, limit_ratio: 0.2, sim_landing_error: 0.02 }),
  row(1, 1, 0, { margin: -0.4, limit_ratio: 1.4, executable: false, sim_landing_error: 0.3, why: 'RSP torque 1.4x its limit' }),
  row(2, 0, 1, { status: 'no_candidate', executable: false, margin: null, limit_ratio: null, sim_status: null, sim_landing_error: null, why: 'no candidate' }),
  row(3, 1, 1, { margin: 0.2, sim_landing_error: null, sim_status: 'time_cap' }),
];

test('a row without a plan or without the column has no value (grey)', () => {
  assert.equal(cellValue(ROWS[0], 'margin'), 0.8);
  assert.equal(cellValue(ROWS[1], 'margin'), -0.4);
  assert.equal(cellValue(ROWS[2], 'margin'), null);
  // a stale number on a row whose plan failed is not shown
  assert.equal(cellValue({ ...ROWS[2], margin: 0.3 }, 'margin'), null);
  assert.equal(cellValue(ROWS[3], 'sim_landing_error'), null);
  assert.equal(cellValue(ROWS[0], 'mc_p90_error'), null);
  assert.equal(cellValue({ ...ROWS[0], margin: NaN }, 'margin'), null);
  assert.throws(() => cellValue(ROWS[0], 'x'), /unknown sweep column/);
});

test('margin: high is bright; errors: low is bright; no value is grey', () => {
  const m = sweepColors(ROWS, 'margin');
  assert.deepEqual(m.range, { min: -0.4, max: 0.8 });
  assert.deepEqual(m.colors[0], viridis(1));  // the best margin
  assert.deepEqual(m.colors[1], viridis(0));  // over the limits
  assert.deepEqual(m.colors[2], NO_PLAN_RGB);
  assert.ok(m.colors[3].every((v, i) => Math.abs(v - viridis((0.2 + 0.4) / 1.2)[i]) < 1e-12));
  const e = sweepColors(ROWS, 'sim_landing_error');
  assert.equal(e.flip, true);
  assert.deepEqual(e.colors[0], viridis(1));  // the smallest error is the bright end
  assert.deepEqual(e.colors[1], viridis(0));
  assert.deepEqual(e.colors[3], NO_PLAN_RGB);
  // one value: the middle of the map; none: all grey
  assert.ok(sweepColors([ROWS[0]], 'margin').colors[0].every((v, i) => Math.abs(v - viridis(0.5)[i]) < 1e-12));
  assert.ok(sweepColors(ROWS, 'mc_p90_error').colors.every((c) => c === NO_PLAN_RGB));
});

test('cells take the grid spacing, sit on the floor under the target and keep the row index', () => {
  assert.deepEqual(cellSize(ROWS).map((v) => +v.toFixed(9)), [0.5, 0.4]);
  assert.deepEqual(cellSize([ROWS[0], ROWS[1]]).map((v) => +v.toFixed(9)), [0.5, 0.5]);  // one row of y: square cells
  assert.deepEqual(cellSize([ROWS[0]]), [0.25, 0.25]);
  const cells = gridCells(ROWS, { groundZ: -1.07, gap: 0 });
  assert.deepEqual(cells.map((c) => c.index), [0, 1, 2, 3]);
  assert.ok(Math.abs(cells[0].center[2] - (-1.046 - BALL_RADIUS_M)) < 0.01);
  assert.ok(cells[0].center[2] > -1.046 - BALL_RADIUS_M);  // lifted off the ground grid
  assert.equal(gridCells([{ index: 0, x: 1, y: 0, z: null }], { groundZ: -2 })[0].center[2] > -2, true);
  assert.ok(Math.abs(gridCells([{ index: 0, x: 1, y: 0, z: null }], { groundZ: -2 })[0].center[2] + 2) < 0.01);
  const gapped = gridCells(ROWS, { gap: 0.1 });
  assert.ok(Math.abs(gapped[0].size[0] - 0.45) < 1e-9 && Math.abs(gapped[0].size[1] - 0.36) < 1e-9);
});

test('quads: two triangles per cell covering the cell, colours per vertex', () => {
  const cells = gridCells(ROWS, { gap: 0 });
  const pos = quadPositions(cells);
  assert.equal(pos.length, 4 * 18);
  const xs = [];
  const ys = [];
  for (let k = 0; k < 6; ++k) { xs.push(pos[18 + 3 * k]); ys.push(pos[18 + 3 * k + 1]); }
  assert.deepEqual([Math.min(...xs), Math.max(...xs)].map((v) => +v.toFixed(5)), [1.75, 2.25]);
  assert.deepEqual([Math.min(...ys), Math.max(...ys)].map((v) => +v.toFixed(5)), [-0.4, 0]);
  // counter-clockwise seen from +z (the normal points up)
  const cross = (o) => (pos[o + 3] - pos[o]) * (pos[o + 7] - pos[o + 1]) - (pos[o + 4] - pos[o + 1]) * (pos[o + 6] - pos[o]);
  assert.ok(cross(0) > 0 && cross(9) > 0);
  assert.equal(cellOfTriangle(0), 0);
  assert.equal(cellOfTriangle(1), 0);
  assert.equal(cellOfTriangle(7), 3);
  const col = quadColors([[1, 0, 0], [0, 0.5, 1]]);
  assert.equal(col.length, 36);
  assert.deepEqual([...col.slice(33, 36)], [0, 0.5, 1]);
  assert.deepEqual([...col.slice(15, 18)], [1, 0, 0]);
});

test('a hovered cell says its plan, margin, simulation and why', () => {
  const s = Object.fromEntries(cellSummary(ROWS[1]));
  assert.equal(s.plan, 'over the limits');
  assert.match(s['×limit / margin'], /^1\.40 \/ -0\.40/);
  assert.match(s.simulation, /landed 0\.300 m off/);
  assert.equal(s.why, 'RSP torque 1.4x its limit');
  const none = Object.fromEntries(cellSummary(ROWS[2]));
  assert.equal(none.plan, 'no candidate');
  assert.equal(none['×limit / margin'], undefined);
  const mc = Object.fromEntries(cellSummary({ ...ROWS[0], mc_runs: 20, mc_landed: 19, mc_p90_error: 0.08, mc_within: 0.85 }));
  assert.equal(mc['Monte Carlo'], '19/20 landed, p90 0.080 m, within 85 %');
});

test('grid errors from the server land on the grid inputs', () => {
  assert.equal(gridField('x', 'must be finite'), 'x_min');
  assert.equal(gridField('x', 'n must be at least 1 (an empty grid has no targets)'), 'x_n');
  assert.equal(gridField('y', 'n = 1 needs min = max'), 'y_n');
  assert.equal(gridField('y', 'max must be >= min'), 'y_max');
  assert.equal(gridField('x', 'the grid has more than 10000 targets'), 'x_n');
  assert.equal(gridField('x[2]'), 'x_n');
  assert.equal(gridField('y.1'), 'y_max');
  assert.equal(gridField('monte_carlo'), null);
  assert.equal(gridField(null), null);
});

test('the address keeps the sweep beside the plan', () => {
  const h = formatHashState({ plan: 'p1', sweep: 'sw_9' }, '#token=t');
  assert.equal(h, '#token=t&plan=p1&sweep=sw_9');
  assert.deepEqual(parseHashState(h), { plan: 'p1', sweep: 'sw_9' });
  assert.deepEqual(parseHashState('#sweep=../x'), {});
});
