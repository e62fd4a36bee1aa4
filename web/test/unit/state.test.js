import { test } from 'node:test';
import assert from 'node:assert/strict';
import { fitBox, MAX_REACH_M } from '../../src/camera_fit.js';
import { formatBytes, readWithProgress } from '../../src/buffers.js';
import { formatRatio, limitTable, planVerdict, TARGET_RADIUS_M } from '../../src/feasibility.js';
import { formatHashState, parseHashState } from '../../src/hash_state.js';

test('the hash state round-trips and keeps foreign keys', () => {
  const h = formatHashState({ map: 'abc123', plan: 'p_1', sim: 's-2', cam: [1, 2.123456, -3, 0, 0, 0.5] }, '#token=xyz&map=old');
  assert.match(h, /^#token=xyz&/);
  const s = parseHashState(h);
  assert.deepEqual(s, { map: 'abc123', plan: 'p_1', sim: 's-2', cam: [1, 2.1235, -3, 0, 0, 0.5] });
  assert.deepEqual(parseHashState('#map=../x&cam=1,2,3&plan=ok'), { plan: 'ok' });
  assert.deepEqual(parseHashState(''), {});
  assert.equal(formatHashState({}, ''), '');
  assert.equal(formatHashState({ map: 'a b' }, '#cam=1,2,3,4,5,6'), '');
});

test('a far target is clamped so the robot stays in the framed box', () => {
  const robot = { min: [-0.5, -0.5, -1], max: [0.5, 0.5, 1] };
  const near = fitBox(robot, [3, 0, -1]);
  assert.equal(near.clamped, false);
  assert.deepEqual(near.max, [3, 0.5, 1]);
  const far = fitBox(robot, [1000, 0, 0]);
  assert.equal(far.clamped, true);
  assert.ok(Math.abs(far.max[0] - MAX_REACH_M) < 1e-9);
  assert.deepEqual(far.min, robot.min);
  assert.deepEqual(fitBox(robot, null).max, robot.max);
  assert.deepEqual(fitBox(robot, [NaN, 0, 0]).max, robot.max);
});

const row = (joint, v, vmax, a, amax, tq = 0, tmax = 0) => ({
  joint, peak_velocity: v, max_velocity: vmax, velocity_ok: v <= vmax, peak_acceleration: a, max_acceleration: amax,
  acceleration_ok: a <= amax, peak_acceleration_time: 0.25, peak_torque: tq, max_torque: tmax, torque_ok: tmax === 0 || tq <= tmax,
});

test('the limit table is sorted worst ratio first', () => {
  const { rows, violations } = limitTable([row('A', 1, 4, 1, 10), row('RSP', 2, 4, 2830, 10), row('B', 5, 4, 1, 10), row('C', 0, 0, 0, 0)]);
  assert.deepEqual(rows.map((r) => r.joint), ['RSP', 'B', 'A', 'C']);
  assert.equal(rows[0].worst.key, 'acceleration');
  assert.equal(rows[0].worst.ratio, 283);
  assert.equal(rows[0].worst.time, 0.25);
  assert.equal(rows[3].worst, null);
  assert.equal(violations, 2);
  assert.equal(formatRatio(283), '283×');
  assert.equal(formatRatio(1.25), '1.25×');
  assert.equal(formatRatio(null), '–');
});

test('the verdict says executable or infeasible and why', () => {
  const ok = planVerdict({ status: 'ok', feasibility: [row('A', 1, 4, 1, 10)], landing_miss_m: 0.001, feasible: true });
  assert.equal(ok.state, 'executable');
  const bad = planVerdict({ status: 'ok', feasibility: [row('A', 1, 4, 1, 10), row('RSP', 2, 4, 2830, 10), row('B', 5, 4, 1, 10)], feasible: false });
  assert.equal(bad.state, 'infeasible');
  assert.match(bad.text, /RSP acceleration 283× its limit \(2 limits exceeded\)/);
  const miss = planVerdict({ status: 'ok', feasibility: [], landing_miss_m: 5.5 });
  assert.equal(miss.state, 'infeasible');
  assert.match(miss.text, /5\.50 m from the target/);
  assert.ok(TARGET_RADIUS_M > 0);
  // the planner's own verdict wins, extra fields are fine
  const own = planVerdict({ status: 'ok', executable: false, why: 'torque of RSP', method: 'executable', feasibility: [] });
  assert.equal(own.text, 'infeasible: torque of RSP');
  assert.equal(planVerdict({ status: 'ok', executable: true }).state, 'executable');
  const none = planVerdict({ status: 'no_candidate', rejected: { ik_failed: 3, collision: 5, limits: 0 } });
  assert.equal(none.state, 'no_candidate');
  assert.match(none.text, /no plan \(no candidate\): candidates rejected: collision 5, ik failed 3/);
  assert.equal(planVerdict(null).state, 'error');
});

test('a body is read with progress against the plain length', async () => {
  const chunks = [new Uint8Array([1, 2, 3]), new Uint8Array([4, 5])];
  const mk = (headers) => new Response(new ReadableStream({ start(c) { for (const x of chunks) c.enqueue(x); c.close(); } }), { headers });
  const seen = [];
  const buf = await readWithProgress(mk({ 'X-Uncompressed-Length': '5' }), (n, t) => seen.push([n, t]));
  assert.deepEqual([...new Uint8Array(buf)], [1, 2, 3, 4, 5]);
  assert.deepEqual(seen, [[0, 5], [3, 5], [5, 5]]);
  const seen2 = [];
  const buf2 = await readWithProgress(mk({ 'Content-Encoding': 'gzip', 'Content-Length': '4' }), (n, t) => seen2.push([n, t]));
  assert.equal(buf2.byteLength, 5);
  assert.equal(seen2.at(-1)[1], null);  // compressed Content-Length is not the total
  assert.equal((await readWithProgress(mk({}))).byteLength, 5);
  assert.equal(formatBytes(1.2e6, 9.8e6), '1.2 / 9.8 MB');
});

test('a failed simulation is described in words', async () => {
  const { failureText } = await import('../../src/sim.js');
  assert.match(failureText({ status: 'diverged', message: 'joint LWY faster than 500 rad/s' }), /diverged.*LWY/);
  assert.match(failureText({ status: 'time_cap' }), /did not land/);
  assert.equal(failureText(null, { state: 'failed', error: 'boom' }), 'boom');
});

test('axis steps are 1, 2 or 5 times a power of ten', async () => {
  const { niceStep } = await import('../../src/viewer.js');
  assert.equal(niceStep(0.13), 0.2);
  assert.equal(niceStep(0.05), 0.05);
  assert.equal(niceStep(3), 5);
  assert.equal(niceStep(7), 10);
  assert.equal(niceStep(0), 1);
});
