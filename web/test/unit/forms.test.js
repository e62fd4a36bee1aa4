import { test } from 'node:test';
import assert from 'node:assert/strict';
import { collect, FieldError, flatten, getPath, parseField, parseVec3, setPath } from '../../src/forms.js';
import { PLAN_FIELDS } from '../../src/plan_fields.js';

test('dotted names nest', () => {
  const o = {};
  setPath(o, 'ik.gain', 2);
  setPath(o, 'ik.method', 'dls');
  setPath(o, 'seed', 1);
  assert.deepEqual(o, { ik: { gain: 2, method: 'dls' }, seed: 1 });
  assert.equal(getPath(o, 'ik.gain'), 2);
  assert.equal(getPath(o, 'ik.x.y'), undefined);
});

test('vectors parse from commas or spaces', () => {
  assert.deepEqual(parseVec3('3, 0, -1.04', 'target'), [3, 0, -1.04]);
  assert.deepEqual(parseVec3(' 1 2 3 ', 'target'), [1, 2, 3]);
  assert.throws(() => parseVec3('1, 2', 'target'), (e) => e instanceof FieldError && e.field === 'target');
  assert.throws(() => parseVec3('1, 2, x', 'target'), FieldError);
});

test('fields parse by type; empty optional fields are left out', () => {
  assert.equal(parseField({ name: 'n', type: 'integer' }, '12'), 12);
  assert.throws(() => parseField({ name: 'n', type: 'integer' }, '1.5'), /whole number/);
  assert.throws(() => parseField({ name: 'x', type: 'number' }, 'abc'), /number/);
  assert.equal(parseField({ name: 'x', type: 'number' }, ''), undefined);
  assert.throws(() => parseField({ name: 'x', type: 'number', required: true }, ' '), /required/);
  assert.equal(parseField({ name: 'c', type: 'checkbox' }, false), false);
  assert.equal(parseField({ name: 's', type: 'select' }, 'dls'), 'dls');
});

test('the plan form round-trips the paper preset', () => {
  const preset = {
    target: [3, 0, -1.045953], release_point: [0, -0.2145, -0.274453], launch: 'pitch', pitch_deg: 45, gravity: 9.81,
    t_e: 0.1, T_r: 0.01, d: 0.02, ik: { method: 'jt', gain: 0, damping: 0.05, max_iterations: 200, tolerance: 1e-4, max_step: 0.1 },
    max_candidates: 2000, solutions: 1, seed: 1, style: 'underhand', entry: 'step', release_index: -1, retarget: false,
    ball_mass: 0.0427, velocity_scale: 1, acceleration_scale: 1, q_initial: null,
  };
  const raws = flatten(PLAN_FIELDS, preset);
  assert.equal(raws.target, '3, 0, -1.045953');
  assert.equal(raws['ik.method'], 'jt');
  assert.equal(raws.retarget, false);
  const body = collect(PLAN_FIELDS, raws);
  for (const f of PLAN_FIELDS) assert.deepEqual(getPath(body, f.name), getPath(preset, f.name), f.name);
  // a null release point (the SRM mean) stays out of the request
  const body2 = collect(PLAN_FIELDS, flatten(PLAN_FIELDS, { ...preset, release_point: null }));
  assert.equal('release_point' in body2, false);
});
