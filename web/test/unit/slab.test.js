import { test } from 'node:test';
import assert from 'node:assert/strict';
import { axisExtent, countInSlab, slabBounds } from '../../src/slab.js';

test('slab bounds are centre +- half the thickness', () => {
  const b = slabBounds({ axis: 'y', center: -0.215, thickness: 0.01 });
  assert.equal(b.axisIndex, 1);
  assert.ok(Math.abs(b.min + 0.22) < 1e-12 && Math.abs(b.max + 0.21) < 1e-12);
  assert.equal(slabBounds({ axis: 'x', center: 1, thickness: 0 }).min, 1);
  assert.throws(() => slabBounds({ axis: 'x', center: 1, thickness: -3 }), /at least 0/);
  assert.throws(() => slabBounds({ axis: 'x', center: 1, thickness: '' }), /numbers/);
  assert.throws(() => slabBounds({ axis: 'w', center: 0, thickness: 1 }), /axis/);
  assert.throws(() => slabBounds({ axis: 'x', center: 'a', thickness: 1 }), /numbers/);
});

test('points in a slab are counted on the chosen axis, ends included', () => {
  const p = Float32Array.from([0, -0.25, 0, 0, -0.5, 0, 5, -0.125, 1, 0, 0, -0.2]);
  assert.equal(countInSlab(p, 1, -0.25, -0.125), 2);
  assert.equal(countInSlab(p, 2, -0.25, -0.125), 1);
  assert.deepEqual(axisExtent(p, 0), [0, 5]);
  assert.deepEqual(axisExtent(new Float32Array(0), 0), [0, 0]);
});
