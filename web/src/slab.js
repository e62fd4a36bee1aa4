// The slab cross-section of a point cloud (the paper's Fig. 2: y in [-0.22, -0.21]).

export const AXES = ['x', 'y', 'z'];

// {axis, center, thickness} -> {axisIndex, min, max}. A negative or non-numeric
// thickness is an error (it would quietly show no points).
export function slabBounds({ axis, center, thickness }) {
  const axisIndex = AXES.indexOf(axis);
  if (axisIndex < 0) throw new Error(`axis must be x, y or z, not '${axis}'`);
  const c = Number(center);
  const t = String(thickness ?? '').trim() === '' ? NaN : Number(thickness);
  if (!Number.isFinite(c) || !Number.isFinite(t)) throw new Error('slab center and thickness must be numbers');
  if (t < 0) throw new Error('slab thickness must be at least 0 m');
  return { axisIndex, min: c - t / 2, max: c + t / 2 };
}

// Points of a Float32Array (3n) whose axis coordinate lies in [min, max].
export function countInSlab(positions, axisIndex, min, max) {
  let n = 0;
  for (let i = axisIndex; i < positions.length; i += 3) {
    const v = positions[i];
    if (v >= min && v <= max) ++n;
  }
  return n;
}

// Extent of one axis of a point cloud: [lo, hi] (0, 0 when empty).
export function axisExtent(positions, axisIndex) {
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = axisIndex; i < positions.length; i += 3) {
    const v = positions[i];
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return lo <= hi ? [lo, hi] : [0, 0];
}
