// Colour maps and the per-point quantities a point cloud can be coloured by.

// Viridis, sampled at 9 stops (matplotlib's), linearly interpolated.
const VIRIDIS = [
  [0.267, 0.005, 0.329], [0.283, 0.141, 0.458], [0.254, 0.265, 0.53], [0.207, 0.372, 0.553],
  [0.164, 0.471, 0.558], [0.128, 0.567, 0.551], [0.135, 0.659, 0.518], [0.267, 0.749, 0.441],
  [0.478, 0.821, 0.318], [0.741, 0.873, 0.15], [0.993, 0.906, 0.144],
];

// t in [0, 1] (clamped; NaN -> 0) -> [r, g, b] in [0, 1].
export function viridis(t) {
  const x = Number.isFinite(t) ? Math.min(1, Math.max(0, t)) : 0;
  const s = x * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(s));
  const f = s - i;
  const a = VIRIDIS[i];
  const b = VIRIDIS[i + 1];
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
}

// Finite min and max of an array ({min: 0, max: 0} when there is none).
export function valueRange(values) {
  let min = Infinity;
  let max = -Infinity;
  for (let i = 0; i < values.length; ++i) {
    const v = values[i];
    if (!Number.isFinite(v)) continue;
    if (v < min) min = v;
    if (v > max) max = v;
  }
  return min <= max ? { min, max } : { min: 0, max: 0 };
}

// Per-point values -> Uint8Array rgb (3 per value), viridis over [min, max].
export function colorize(values, range = valueRange(values)) {
  const out = new Uint8Array(values.length * 3);
  const span = range.max - range.min;
  const lut = new Uint8Array(256 * 3);
  for (let k = 0; k < 256; ++k) {
    const c = viridis(k / 255);
    lut[3 * k] = Math.round(c[0] * 255);
    lut[3 * k + 1] = Math.round(c[1] * 255);
    lut[3 * k + 2] = Math.round(c[2] * 255);
  }
  for (let i = 0; i < values.length; ++i) {
    const t = span > 0 ? (values[i] - range.min) / span : 0.5;
    const k = Number.isFinite(t) ? Math.round(Math.min(1, Math.max(0, t)) * 255) : 0;
    out[3 * i] = lut[3 * k];
    out[3 * i + 1] = lut[3 * k + 1];
    out[3 * i + 2] = lut[3 * k + 2];
  }
  return out;
}

// Quantities computed from the positions alone; the others (manipulability, joint
// margin) come from the server, see srm.js.
export const LOCAL_QUANTITIES = {
  x: 'x (base frame)',
  y: 'y (base frame)',
  z: 'height z (base frame)',
  distance: 'distance from the base origin',
};

// positions: Float32Array of 3n -> Float32Array of n.
export function pointQuantity(positions, name) {
  const n = Math.floor(positions.length / 3);
  const out = new Float32Array(n);
  const axis = { x: 0, y: 1, z: 2 }[name];
  if (axis !== undefined) {
    for (let i = 0; i < n; ++i) out[i] = positions[3 * i + axis];
  } else if (name === 'distance') {
    for (let i = 0; i < n; ++i) {
      const x = positions[3 * i];
      const y = positions[3 * i + 1];
      const z = positions[3 * i + 2];
      out[i] = Math.sqrt(x * x + y * y + z * z);
    }
  } else {
    throw new Error(`unknown point quantity '${name}'`);
  }
  return out;
}

// CSS colour of a [r, g, b] in [0, 1] (legends).
export function cssColor(rgb) {
  const h = (v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, '0');
  return `#${h(rgb[0])}${h(rgb[1])}${h(rgb[2])}`;
}
