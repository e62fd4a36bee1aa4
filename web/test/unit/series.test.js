import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ApiError } from '../../src/errors.js';
import { decimate, eventBands, jointLimits, nextEvery, plotData, PLOTS } from '../../src/series.js';

test('limits come from the series first, then the other sources', () => {
  const l = jointLimits(
    { name: 'RSP', limits: { lower: -2.6, upper: 2.6, velocity: 5, acceleration: 0, torque: null } },
    { joint: 'RSP', max_acceleration: 12, max_torque: 0 },
    { name: 'RSP', lower: -9, max_velocity: 99, max_effort: 40 },
  );
  assert.deepEqual(l, { lower: -2.6, upper: 2.6, max_velocity: 5, max_acceleration: 12, max_torque: 40 });
  assert.deepEqual(jointLimits(undefined), { lower: null, upper: null, max_velocity: null, max_acceleration: null, max_torque: null });
});

test('plot data has commanded, measured and both limit lines', () => {
  const t = [0, 0.1, 0.2];
  const joint = { q_cmd: [0, 1, 2], q: [0, 0.9, 1.9], qd_cmd: [1, 1, 1], qd: [1, 1, 1], tau: [1, 2, 3], tau_demand: [1, 2, 4] };
  const limits = { lower: -1, upper: 3, max_velocity: 5, max_acceleration: null, max_torque: 3.5 };
  const pos = plotData(t, joint, PLOTS.find((p) => p.key === 'position'), limits);
  assert.deepEqual(pos, [t, [0, 1, 2], [0, 0.9, 1.9], [-1, -1, -1], [3, 3, 3]]);
  const vel = plotData(t, joint, PLOTS.find((p) => p.key === 'velocity'), limits);
  assert.deepEqual(vel.slice(3), [[-5, -5, -5], [5, 5, 5]]);
  const acc = plotData(t, joint, PLOTS.find((p) => p.key === 'acceleration'), limits);
  assert.deepEqual(acc.slice(1), [[null, null, null], [null, null, null], [null, null, null], [null, null, null]]);
  const tq = plotData(t, joint, PLOTS.find((p) => p.key === 'torque'), limits);
  assert.deepEqual(tq[1], [1, 2, 4]);  // demanded first
});

test('torque events become bands of their joint', () => {
  const ev = [{ joint: 'RSP', t_start: 0.3, t_end: 0.35 }, { joint: 'REP', t_start: 1, t_end: 2 }, { joint: 'RSP', t_start: 0.5 }];
  assert.deepEqual(eventBands(ev, 'RSP'), [[0.3, 0.35], [0.5, 0.5]]);
  assert.deepEqual(eventBands(undefined, 'RSP'), []);
});

test('decimation keeps every n-th sample', () => {
  assert.deepEqual(decimate([[0, 1, 2, 3, 4]], 2), [[0, 2, 4]]);
  assert.deepEqual(decimate([[0, 1]], 1), [[0, 1]]);
});

test('a too-long answer asks for a larger decimation', () => {
  const e = new ApiError({ status: 422, error: 'invalid_value', field: 'every', detail: 'gives 6000 samples; at most 5000 (raise every to 2)' });
  assert.equal(nextEvery(e, 1), 2);
  assert.equal(nextEvery(e, 5), 50);
  assert.equal(nextEvery(new ApiError({ status: 422, field: 'every', detail: 'x' }), 3), 30);
  assert.equal(nextEvery(new ApiError({ status: 404, field: 'id' }), 3), null);
});

test('tick labels stay short and the range keeps the limit lines visible', async () => {
  const { tickLabel, clipRange } = await import('../../src/series.js');
  assert.equal(tickLabel(-20000), '-20k');
  assert.equal(tickLabel(250000), '250k');
  assert.equal(tickLabel(2.5e6), '2.5M');
  assert.equal(tickLabel(0.25), '0.25');
  assert.equal(tickLabel(0), '0');
  assert.equal(tickLabel(1.5e-4), '1.5e-4');
  // a spike 283x the limit: clipped at 3x, the limits inside
  const [a, b] = clipRange(-2830, 2830, -10, 10, 3);
  assert.ok(a < -30 && a > -34 && b > 30 && b < 34);
  const [c, d] = clipRange(-1, 1, -10, 10, 3);
  assert.ok(c < -10 && d > 10);
  const [e, f] = clipRange(-2830, 2830, null, null, 3);
  assert.ok(e < -2830 && f > 2830);
  const [g, h] = clipRange(5, 5, null, null, null);
  assert.ok(g < 5 && h > 5);
});
