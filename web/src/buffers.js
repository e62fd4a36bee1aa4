// Binary buffers from the server, decoded without copies where the layout allows.
// All of them are little-endian; on a big-endian host the bytes are swapped first.

const LITTLE = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;

function float32View(buffer, byteOffset, count) {
  if (LITTLE) return new Float32Array(buffer, byteOffset, count);
  const dv = new DataView(buffer, byteOffset, count * 4);
  const out = new Float32Array(count);
  for (let i = 0; i < count; ++i) out[i] = dv.getFloat32(i * 4, true);
  return out;
}

function uint32View(buffer, byteOffset, count) {
  if (LITTLE) return new Uint32Array(buffer, byteOffset, count);
  const dv = new DataView(buffer, byteOffset, count * 4);
  const out = new Uint32Array(count);
  for (let i = 0; i < count; ++i) out[i] = dv.getUint32(i * 4, true);
  return out;
}

// GET api/srm/{id}/points: float32 x y z per point -> Float32Array of 3n (a view).
export function decodePoints(buffer) {
  if (!(buffer instanceof ArrayBuffer)) throw new TypeError('decodePoints needs an ArrayBuffer');
  if (buffer.byteLength % 12 !== 0) throw new Error(`point buffer of ${buffer.byteLength} bytes is not a multiple of 12`);
  return float32View(buffer, 0, buffer.byteLength / 4);
}

// One mesh of api/robot/meshes.bin, as described by the JSON index:
// {vertex_offset, vertex_count, index_offset, index_count} (offsets in bytes).
export function meshArrays(buffer, mesh) {
  const { vertex_offset: vo, vertex_count: vc, index_offset: io, index_count: ic } = mesh;
  for (const [k, v] of Object.entries({ vo, vc, io, ic }))
    if (!Number.isInteger(v) || v < 0) throw new Error(`mesh index field ${k} is not a count: ${v}`);
  if (vo % 4 !== 0 || io % 4 !== 0) throw new Error('mesh offsets must be 4-byte aligned');
  if (vo + vc * 12 > buffer.byteLength || io + ic * 4 > buffer.byteLength)
    throw new Error('mesh index points past the end of the buffer');
  if (ic % 3 !== 0) throw new Error(`index count ${ic} is not a multiple of 3`);
  const positions = float32View(buffer, vo, vc * 3);
  const indices = uint32View(buffer, io, ic);
  for (let i = 0; i < ic; ++i) if (indices[i] >= vc) throw new Error(`index ${indices[i]} out of ${vc} vertices`);
  return { positions, indices };
}

const PLY_TYPES = {
  char: 1, int8: 1, uchar: 1, uint8: 1, short: 2, int16: 2, ushort: 2, uint16: 2,
  int: 4, int32: 4, uint: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8,
};

function readPlyScalar(dv, offset, type) {
  switch (type) {
    case 'char': case 'int8': return dv.getInt8(offset);
    case 'uchar': case 'uint8': return dv.getUint8(offset);
    case 'short': case 'int16': return dv.getInt16(offset, true);
    case 'ushort': case 'uint16': return dv.getUint16(offset, true);
    case 'int': case 'int32': return dv.getInt32(offset, true);
    case 'uint': case 'uint32': return dv.getUint32(offset, true);
    case 'float': case 'float32': return dv.getFloat32(offset, true);
    default: return dv.getFloat64(offset, true);
  }
}

// A binary little-endian PLY point cloud (GET api/srm/{id}/points.ply?color=...):
// returns {count, properties, column(name) -> Float32Array}. Only vertex elements
// with scalar properties, which is what the server writes.
export function parsePly(buffer) {
  const bytes = new Uint8Array(buffer);
  const probe = new TextDecoder().decode(bytes.subarray(0, Math.min(bytes.length, 4096)));
  const end = probe.indexOf('end_header\n');
  if (!probe.startsWith('ply\n') || end < 0) throw new Error('not a PLY file');
  const headerBytes = new TextEncoder().encode(probe.slice(0, end + 'end_header\n'.length)).length;
  const lines = probe.slice(0, end).split('\n');
  let count = 0;
  let inVertex = false;
  const properties = [];
  for (const line of lines) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'format' && w[1] !== 'binary_little_endian') throw new Error(`PLY format ${w[1]} is not supported`);
    if (w[0] === 'element') {
      inVertex = w[1] === 'vertex';
      if (inVertex) count = Number(w[2]);
    } else if (w[0] === 'property' && inVertex) {
      if (w[1] === 'list' || !(w[1] in PLY_TYPES)) throw new Error(`PLY property type ${w[1]} is not supported`);
      properties.push({ type: w[1], name: w[2] });
    }
  }
  let stride = 0;
  for (const p of properties) {
    p.offset = stride;
    stride += PLY_TYPES[p.type];
  }
  if (headerBytes + stride * count > buffer.byteLength) throw new Error('PLY file is truncated');
  const dv = new DataView(buffer, headerBytes);
  return {
    count,
    properties: properties.map((p) => p.name),
    column(name) {
      const p = properties.find((q) => q.name === name);
      if (!p) throw new Error(`PLY has no property '${name}'`);
      const out = new Float32Array(count);
      for (let i = 0; i < count; ++i) out[i] = readPlyScalar(dv, i * stride + p.offset, p.type);
      return out;
    },
  };
}

// A fetch Response body as an ArrayBuffer, calling onProgress(received, total) per chunk.
// `total` is the plain (uncompressed) length when known (X-Uncompressed-Length), else
// null: over gzip, Content-Length counts compressed bytes while the stream yields plain ones.
export async function readWithProgress(response, onProgress) {
  const plain = Number(response.headers.get('X-Uncompressed-Length'));
  const length = Number(response.headers.get('Content-Length'));
  const encoded = Boolean(response.headers.get('Content-Encoding'));
  const total = plain > 0 ? plain : !encoded && length > 0 ? length : null;
  if (!response.body || !onProgress) return response.arrayBuffer();
  const reader = response.body.getReader();
  let buf = new Uint8Array(total ?? 1 << 20);
  let n = 0;
  onProgress(0, total);
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    if (n + value.length > buf.length) {
      const bigger = new Uint8Array(Math.max(buf.length * 2, n + value.length));
      bigger.set(buf.subarray(0, n));
      buf = bigger;
    }
    buf.set(value, n);
    n += value.length;
    onProgress(n, total);
  }
  return n === buf.length ? buf.buffer : buf.slice(0, n).buffer;
}

// "1.2 / 9.8 MB"
export function formatBytes(received, total) {
  const mb = (b) => (b / 1e6).toFixed(b < 1e7 ? 1 : 0);
  return total ? `${mb(received)} / ${mb(total)} MB` : `${mb(received)} MB`;
}
