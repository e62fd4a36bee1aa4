// Scene objects for trajectories: phase-coloured end-effector paths, the velocity line,
// the ball's arc, markers and arrows. Input points are world-frame [x, y, z] from the server.
import * as THREE from 'three';
import { PHASE_COLORS, phaseRuns } from './feasibility.js';

export function tube(points, color, radius = 0.004) {
  const v = points.map((p) => new THREE.Vector3(p[0], p[1], p[2]));
  if (v.length < 2) return marker(points[0] ?? [0, 0, 0], color, radius * 1.5);
  const path = new THREE.CurvePath();
  for (let i = 1; i < v.length; ++i) if (!v[i].equals(v[i - 1])) path.add(new THREE.LineCurve3(v[i - 1], v[i]));
  if (path.curves.length === 0) return marker(points[0], color, radius * 1.5);
  const geom = new THREE.TubeGeometry(path, Math.min(2000, path.curves.length * 2), radius, 8, false);
  return new THREE.Mesh(geom, new THREE.MeshStandardMaterial({ color, roughness: 0.5 }));
}

export function marker(p, color, radius = 0.015) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12), new THREE.MeshStandardMaterial({ color }));
  m.position.set(p[0], p[1], p[2]);
  return m;
}

export function arrow(from, dir, length, color) {
  const d = new THREE.Vector3(...dir);
  if (d.lengthSq() === 0) return new THREE.Group();
  return new THREE.ArrowHelper(d.normalize(), new THREE.Vector3(...from), length, color, 0.05, 0.025);
}

// points[i] with phases[i]: one tube per run of a phase, in the phase's colour. Drawn
// over everything (no depth test, after the opaque pass): the path runs inside the SRM
// cloud, which would otherwise hide it.
export function phasePath(points, phases) {
  const g = new THREE.Group();
  g.name = 'phase-path';
  for (const run of phaseRuns(phases)) {
    const color = PHASE_COLORS[run.phase] ?? '#6b7280';
    const t = tube(points.slice(run.from, run.to + 1), color, run.phase === 'velocity' ? 0.007 : 0.004);
    t.userData.phase = run.phase;
    t.material.depthTest = false;
    t.material.transparent = true;
    t.renderOrder = 10;
    g.add(t);
  }
  return g;
}

// A dashed line between two points (landing error).
export function dashed(a, b, color) {
  const geom = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(...a), new THREE.Vector3(...b)]);
  const line = new THREE.Line(geom, new THREE.LineDashedMaterial({ color, dashSize: 0.03, gapSize: 0.02 }));
  line.computeLineDistances();
  return line;
}
