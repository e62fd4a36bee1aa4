// Which box the camera frames for the robot and a target. A far target (1000 m) must not
// push the robot out of view or past the far plane: past `maxReach` from the robot's
// centre, the box reaches only maxReach towards the target.
// Boxes are {min: [x, y, z], max: [x, y, z]}; pure so it is unit-tested.

export const MAX_REACH_M = 6;

export function fitBox(robotBox, target, maxReach = MAX_REACH_M) {
  const min = [...robotBox.min];
  const max = [...robotBox.max];
  if (!target || !target.every?.(Number.isFinite)) return { min, max, clamped: false };
  const c = min.map((v, i) => (v + max[i]) / 2);
  const d = target.map((v, i) => v - c[i]);
  const dist = Math.hypot(...d);
  const k = dist > maxReach ? maxReach / dist : 1;
  const p = c.map((v, i) => v + d[i] * k);
  for (let i = 0; i < 3; ++i) {
    min[i] = Math.min(min[i], p[i]);
    max[i] = Math.max(max[i], p[i]);
  }
  return { min, max, clamped: k < 1 };
}
