import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ApiError, describeError, fieldPath, matchField, parseErrorBody } from '../../src/errors.js';

test('API error bodies become ApiErrors with their field', () => {
  const e = parseErrorBody(422, '{"error":"invalid_value","detail":"must be at least 1","field":"samples"}');
  assert.ok(e instanceof ApiError);
  assert.equal(e.status, 422);
  assert.equal(e.error, 'invalid_value');
  assert.equal(e.detail, 'must be at least 1');
  assert.equal(e.field, 'samples');
  assert.equal(describeError(e), 'samples: must be at least 1');
});

test('non-JSON bodies still give a readable message', () => {
  const e = parseErrorBody(502, '<html>Bad gateway</html>');
  assert.equal(e.field, null);
  assert.equal(e.error, 'http_502');
  assert.match(e.detail, /Bad gateway/);
  assert.equal(parseErrorBody(500, '').detail, 'HTTP 500');
  assert.equal(parseErrorBody(400, '{"error":"x","field":""}').field, null);
});

test('field paths split dots and indices', () => {
  assert.deepEqual(fieldPath('request.ik.gain'), ['request', 'ik', 'gain']);
  assert.deepEqual(fieldPath('target[1]'), ['target', '1']);
  assert.deepEqual(fieldPath(null), []);
});

test('errors go to the longest matching known field', () => {
  const known = ['samples', 'ik', 'ik.gain', 'target', 'q.RSP', 'chain_tip'];
  assert.equal(matchField(known, 'samples'), 'samples');
  assert.equal(matchField(known, 'ik.gain'), 'ik.gain');
  assert.equal(matchField(known, 'ik.method'), 'ik');
  assert.equal(matchField(known, 'request.ik.gain'), 'ik.gain');
  assert.equal(matchField(known, 'target[2]'), 'target');
  assert.equal(matchField(known, 'q.RSP'), 'q.RSP');
  assert.equal(matchField(known, 'q.LSP'), null);
  assert.equal(matchField(known, 'Content-Type'), null);
  assert.equal(matchField(known, null), null);
});

test('network and abort errors are described', () => {
  assert.match(describeError(new TypeError('Failed to fetch')), /network error/);
  assert.equal(describeError({ name: 'AbortError' }), 'cancelled');
  assert.equal(describeError(new Error('boom')), 'boom');
});

test('an envelope prefix goes to the field inside it, and only then to the envelope', () => {
  const sim = ['dt', 'interpolation', 'bandwidth_hz', 'plan', 'options'];
  assert.equal(matchField(sim, 'options.dt'), 'dt');
  assert.equal(matchField(sim, 'options.bandwidth_hz'), 'bandwidth_hz');
  assert.equal(matchField(sim, 'options.nothing'), 'options');
  assert.equal(matchField(sim, 'plan'), 'plan');
  const plan = ['target', 'pitch_deg', 'ik.gain', 'srm', 'q_initial'];
  assert.equal(matchField(plan, 'request.pitch_deg'), 'pitch_deg');
  assert.equal(matchField(plan, 'request.target[0]'), 'target');
  assert.equal(matchField(plan, 'request.q_initial.RSP'), 'q_initial');
  assert.equal(matchField(plan, 'request.unknown'), null);
});

test('every plan and simulation field takes the errors the server names it by', async () => {
  const { PLAN_FIELDS, SIM_FIELDS } = await import('../../src/plan_fields.js');
  const plan = [...PLAN_FIELDS.map((f) => f.name), 'srm', 'preset', 'q_initial'];
  for (const f of PLAN_FIELDS) {
    assert.equal(matchField(plan, `request.${f.name}`), f.name);
    assert.equal(matchField(plan, f.name), f.name);
  }
  assert.equal(matchField(plan, 'request.target[2]'), 'target');
  const sim = [...SIM_FIELDS.map((f) => f.name), 'plan'];
  for (const f of SIM_FIELDS) assert.equal(matchField(sim, `options.${f.name}`), f.name);
});
