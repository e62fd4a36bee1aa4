import { test } from 'node:test';
import assert from 'node:assert/strict';
import { decodePoints, meshArrays, parsePly } from '../../src/buffers.js';

function f32le(values) {
  const dv = new DataView(new ArrayBuffer(values.length * 4));
  values.forEach((v, i) => dv.setFloat32(i * 4, v, true));
  return dv.buffer;
}

test('point buffers decode as xyz triples without a copy', () => {
  const buf = f32le([1, 2, 3, -0.5, 0.25, 4]);
  const p = decodePoints(buf);
  assert.equal(p.length, 6);
  assert.equal(p.buffer, buf);
  assert.deepEqual(Array.from(p), [1, 2, 3, -0.5, 0.25, 4]);
  assert.equal(decodePoints(new ArrayBuffer(0)).length, 0);
});

test('a point buffer that is not whole triples is rejected', () => {
  assert.throws(() => decodePoints(new ArrayBuffer(16)), /multiple of 12/);
  assert.throws(() => decodePoints(new Uint8Array(12)), /ArrayBuffer/);
});

test('mesh arrays follow the index offsets', () => {
  // 3 vertices (36 bytes) then 3 indices (12 bytes).
  const buf = new ArrayBuffer(48);
  const dv = new DataView(buf);
  [0, 0, 0, 1, 0, 0, 0, 1, 0].forEach((v, i) => dv.setFloat32(i * 4, v, true));
  [0, 1, 2].forEach((v, i) => dv.setUint32(36 + i * 4, v, true));
  const m = meshArrays(buf, { vertex_offset: 0, vertex_count: 3, index_offset: 36, index_count: 3 });
  assert.deepEqual(Array.from(m.positions), [0, 0, 0, 1, 0, 0, 0, 1, 0]);
  assert.deepEqual(Array.from(m.indices), [0, 1, 2]);
  assert.throws(() => meshArrays(buf, { vertex_offset: 0, vertex_count: 5, index_offset: 36, index_count: 3 }), /past the end|out of/);
  assert.throws(() => meshArrays(buf, { vertex_offset: 0, vertex_count: 2, index_offset: 36, index_count: 3 }), /out of 2/);
  assert.throws(() => meshArrays(buf, { vertex_offset: 2, vertex_count: 1, index_offset: 36, index_count: 3 }), /aligned/);
});

function plyBuffer(rows) {
  const header = 'ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex ' + rows.length +
    '\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n' +
    'property uchar blue\nproperty float value\nend_header\n';
  const h = new TextEncoder().encode(header);
  const buf = new ArrayBuffer(h.length + rows.length * 19);
  new Uint8Array(buf).set(h);
  const dv = new DataView(buf, h.length);
  rows.forEach((r, i) => {
    const o = i * 19;
    dv.setFloat32(o, r[0], true); dv.setFloat32(o + 4, r[1], true); dv.setFloat32(o + 8, r[2], true);
    dv.setUint8(o + 12, r[3]); dv.setUint8(o + 13, r[4]); dv.setUint8(o + 14, r[5]);
    dv.setFloat32(o + 15, r[6], true);
  });
  return buf;
}

test('the server PLY layout parses column by column', () => {
  const ply = parsePly(plyBuffer([[1, 2, 3, 10, 20, 30, 0.5], [4, 5, 6, 40, 50, 60, 0.25]]));
  assert.equal(ply.count, 2);
  assert.deepEqual(ply.properties, ['x', 'y', 'z', 'red', 'green', 'blue', 'value']);
  assert.deepEqual(Array.from(ply.column('value')), [0.5, 0.25]);
  assert.deepEqual(Array.from(ply.column('green')), [20, 50]);
  assert.deepEqual(Array.from(ply.column('z')), [3, 6]);
  assert.throws(() => ply.column('nope'), /no property/);
});

test('truncated or foreign PLY files are rejected', () => {
  const whole = plyBuffer([[1, 2, 3, 1, 1, 1, 1]]);
  assert.throws(() => parsePly(whole.slice(0, whole.byteLength - 1)), /truncated/);
  assert.throws(() => parsePly(new TextEncoder().encode('hello').buffer), /not a PLY/);
  const ascii = new TextEncoder().encode('ply\nformat ascii 1.0\nelement vertex 0\nend_header\n').buffer;
  assert.throws(() => parsePly(ascii), /not supported/);
});
