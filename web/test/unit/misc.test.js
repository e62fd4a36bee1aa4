import { test } from 'node:test';
import assert from 'node:assert/strict';
import { feasibilityRows, phaseRuns } from '../../src/feasibility.js';
import { formatEta, formatNumber, formatPercent } from '../../src/format.js';
import { latestOnly } from '../../src/latest.js';
import { collidingLinks, lowestZ, posesFromFk, posesFromFrame } from '../../src/poses.js';

test('feasibility rows mark each violated limit', () => {
  const { rows, violations } = feasibilityRows([
    { joint: 'RSP', peak_velocity: 2, max_velocity: 4, velocity_ok: true, peak_acceleration: 30, max_acceleration: 12,
      acceleration_ok: false, peak_torque: 5, max_torque: 0, torque_ok: true, peak_torque_time: 0.3 },
    { joint: 'REP', peak_velocity: 1, max_velocity: 4, velocity_ok: true, peak_acceleration: 1, max_acceleration: 12,
      acceleration_ok: true, peak_torque: 1, max_torque: 10, torque_ok: true },
  ]);
  assert.equal(violations, 1);
  assert.equal(rows[0].ok, false);
  assert.equal(rows[1].ok, true);
  const acc = rows[0].cells.find((c) => c.key === 'acceleration');
  assert.equal(acc.ok, false);
  assert.equal(acc.ratio, 2.5);
  const tq = rows[0].cells.find((c) => c.key === 'torque');
  assert.equal(tq.limit, null);  // 0 = unknown
  assert.equal(tq.ratio, null);
  assert.equal(tq.time, 0.3);
  assert.deepEqual(feasibilityRows(undefined), { rows: [], violations: 0 });
});

test('phase runs share their boundary samples', () => {
  assert.deepEqual(phaseRuns(['setup', 'setup', 'velocity', 'velocity', 'stop']), [
    { phase: 'setup', from: 0, to: 2 },
    { phase: 'velocity', from: 2, to: 4 },
    { phase: 'stop', from: 4, to: 4 },
  ]);
  assert.deepEqual(phaseRuns([]), []);
});

test('formatting', () => {
  assert.equal(formatEta(null), '–');
  assert.equal(formatEta(0.2), '< 1 s');
  assert.equal(formatEta(42.4), '42 s');
  assert.equal(formatEta(125), '2 min 05 s');
  assert.equal(formatEta(7260), '2 h 01 min');
  assert.equal(formatNumber(1.23456, 2), '1.23');
  assert.equal(formatNumber(null), '–');
  assert.equal(formatNumber(123456), '1.23e+5');
  assert.equal(formatPercent(0.456), '46 %');
  assert.equal(formatPercent(3), '100 %');
});

test('poses from FK and from frames are the same shape', () => {
  const fk = posesFromFk({ links: [{ name: 'Torso', xyz: [0, 0, 0], quat_wxyz: [1, 0, 0, 0] },
    { name: 'Foot', xyz: [0, 0, -1], quat_wxyz: [1, 0, 0, 0] }] });
  const fr = posesFromFrame(['Torso', 'Foot'], [[0, 0, 0, 1, 0, 0, 0], [0, 0, -1, 1, 0, 0, 0]]);
  assert.deepEqual([...fk.entries()], [...fr.entries()]);
  assert.equal(lowestZ(fk), -1);
  assert.equal(lowestZ(new Map()), null);
  assert.throws(() => posesFromFrame(['a'], []), /poses for 1 links/);
  assert.throws(() => posesFromFrame(['a'], [[1, 2, 3]]), /not \[x,y,z/);
});

test('colliding links and pairs, deepest first', () => {
  const c = collidingLinks({ contacts: [{ link_a: 'A', link_b: 'B', depth: 0.01 }, { link_a: 'C', link_b: 'A', depth: 0.05 }] });
  assert.deepEqual([...c.links].sort(), ['A', 'B', 'C']);
  assert.deepEqual(c.pairs[0], ['C', 'A', 0.05]);
  assert.equal(collidingLinks({ free: true, contacts: [] }).pairs.length, 0);
});

test('latestOnly keeps one call in flight and runs the newest pending one', async () => {
  const seen = [];
  const resolvers = [];
  const call = latestOnly((v) => new Promise((r) => { seen.push(v); resolvers.push(r); }));
  call(1);
  call(2);
  call(3);
  call(4);
  assert.deepEqual(seen, [1]);
  resolvers.shift()();
  await new Promise((r) => setTimeout(r, 0));
  assert.deepEqual(seen, [1, 4]);
  assert.equal(call.idle(), false);
  resolvers.shift()();
  await new Promise((r) => setTimeout(r, 0));
  assert.equal(call.idle(), true);
});
