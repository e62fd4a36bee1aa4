import { test } from 'node:test';
import assert from 'node:assert/strict';
import { colorize, cssColor, pointQuantity, valueRange, viridis } from '../../src/colormap.js';

test('viridis runs from dark purple to yellow and clamps', () => {
  assert.deepEqual(viridis(0).map((v) => +v.toFixed(3)), [0.267, 0.005, 0.329]);
  assert.deepEqual(viridis(1).map((v) => +v.toFixed(3)), [0.993, 0.906, 0.144]);
  assert.deepEqual(viridis(-5), viridis(0));
  assert.deepEqual(viridis(7), viridis(1));
  assert.deepEqual(viridis(NaN), viridis(0));
  const mid = viridis(0.5);
  assert.ok(mid[1] > viridis(0)[1] && mid[1] < viridis(1)[1]);
});

test('value ranges skip non-finite values', () => {
  assert.deepEqual(valueRange([3, NaN, -1, Infinity, 2]), { min: -1, max: 3 });
  assert.deepEqual(valueRange([]), { min: 0, max: 0 });
});

test('colorize maps the range ends to the map ends', () => {
  const c = colorize(Float32Array.from([0, 10, 5]));
  assert.equal(c.length, 9);
  assert.deepEqual(Array.from(c.slice(0, 3)), viridis(0).map((v) => Math.round(v * 255)));
  assert.deepEqual(Array.from(c.slice(3, 6)), viridis(1).map((v) => Math.round(v * 255)));
  // a constant field is coloured from the middle of the map, not NaN
  const flat = colorize([2, 2]);
  assert.deepEqual(Array.from(flat.slice(0, 3)), Array.from(flat.slice(3, 6)));
});

test('point quantities come from the positions', () => {
  const p = Float32Array.from([3, 4, 0, -1, 2, -2]);
  assert.deepEqual(Array.from(pointQuantity(p, 'x')), [3, -1]);
  assert.deepEqual(Array.from(pointQuantity(p, 'z')), [0, -2]);
  assert.deepEqual(Array.from(pointQuantity(p, 'distance')), [5, 3]);
  assert.throws(() => pointQuantity(p, 'mass'), /unknown/);
});

test('css colours are hex', () => {
  assert.equal(cssColor([1, 0, 0.5]), '#ff0080');
});
