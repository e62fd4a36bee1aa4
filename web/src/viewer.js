// The three.js scene: renderer, z-up camera with orbit controls, lights, ground, target,
// named overlays, camera presets, an axes triad and screenshots. Renders on demand, not
// in a loop.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TARGET_RADIUS_M } from './feasibility.js';

const THEMES = {
  light: { clear: 0xf3f4f6, ground: 0xe5e7eb, grid: [0x9ca3af, 0xc7cbd1] },
  dark: { clear: 0x111827, ground: 0x1f2937, grid: [0x6b7280, 0x374151] },
};
const SVG_NS = 'http://www.w3.org/2000/svg';

// Directions from the look-at point to the camera (world frame, z up, robot facing +x).
const PRESETS = {
  front: [1, 0, 0.05],
  side: [0, -1, 0.05],
  top: [-0.01, 0, 1],  // a hair off the pole: +x points up the screen
  oblique: [1, -0.9, 0.55],  // the paper's view: front-right, from above
  // looking along an axis onto a slab (the SRM cross-section, Fig. 2)
  'along-x': [1, 0, 0],
  'along-y': [0, -1, 0],
  'along-z': [-0.01, 0, 1],
};

export class Viewer {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.localClippingEnabled = true;
    this.renderer.setClearColor(THEMES.light.clear);
    this.renderer.domElement.setAttribute('aria-label', '3D view: drag to orbit, right-drag to pan, wheel to zoom');
    this.renderer.domElement.setAttribute('role', 'img');
    container.append(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.perspective = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
    this.perspective.up.set(0, 0, 1);
    this.camera = this.perspective;  // or this.ortho (setOrthographic)
    this.ortho = null;
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    this.controls.addEventListener('start', () => this.onCameraStart?.());
    this.controls.addEventListener('end', () => this.onCameraEnd?.());
    this.onCameraEnd = null;
    this.onCameraStart = null;

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, -2, 5);
    this.scene.add(sun);

    this.groundZ = -1.074453;
    this.ground = new THREE.Group();
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(12, 12),
      new THREE.MeshStandardMaterial({ color: THEMES.light.ground, roughness: 1, side: THREE.DoubleSide }));
    this.groundPlane = plane;
    const grid = new THREE.GridHelper(12, 24, ...THEMES.light.grid);
    this.grid = grid;
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 0.001;
    plane.position.x = grid.position.x = 2;
    this.ground.add(plane, grid);
    this.scene.add(this.ground);

    this.target = new THREE.Group();
    const ring = new THREE.Mesh(new THREE.RingGeometry(0.6 * TARGET_RADIUS_M, TARGET_RADIUS_M, 40), new THREE.MeshBasicMaterial({ color: 0xdc2626, side: THREE.DoubleSide }));
    const dot = new THREE.Mesh(new THREE.CircleGeometry(0.025, 24), new THREE.MeshBasicMaterial({ color: 0xdc2626, side: THREE.DoubleSide }));
    ring.position.z = dot.position.z = 0.002;
    this.target.add(ring, dot);
    this.target.visible = false;
    this.scene.add(this.target);
    this.setGround(this.groundZ);

    this.overlays = new Map();
    this.focus = new THREE.Vector3(0.3, 0, -0.3);
    this.animators = new Set();
    this.pending = false;
    this.lastInfo = { points: 0, triangles: 0, lines: 0, calls: 0, frames: 0 };
    this.setPreset('oblique');
    this.triad = this.makeTriad();
    // Where the target is when it lies outside the view (a 1000 m throw): an arrow at the edge.
    this.targetHint = document.createElement('div');
    this.targetHint.className = 'target-hint';
    this.targetHint.id = 'target-hint';
    this.targetHint.hidden = true;
    container.append(this.targetHint);
    this.metric = document.createElement('div');
    this.metric.className = 'metric-axes';
    this.metric.id = 'metric-axes';
    this.metric.hidden = true;
    container.append(this.metric);

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.perspective.aspect = w / h;
    this.perspective.updateProjectionMatrix();
    if (this.ortho) this.sizeOrtho();
    this.requestRender();
  }

  // Orthographic projection (the paper's Fig. 2 cross-section: true lengths, metric axes)
  // or perspective. The camera keeps its pose; OrbitControls zooms the ortho view.
  setOrthographic(on) {
    if (on === Boolean(this.camera.isOrthographicCamera)) return;
    const from = this.camera;
    let to = this.perspective;
    if (on) {
      if (!this.ortho) this.ortho = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.005, 200);
      to = this.ortho;
      to.zoom = 1;
    }
    to.up.set(0, 0, 1);
    to.position.copy(from.position);
    to.quaternion.copy(from.quaternion);
    this.camera = to;
    this.controls.object = to;
    if (on) this.sizeOrtho();
    this.fitClipPlanes();
    this.controls.update();
    this.metric.hidden = !on;
    this.requestRender();
  }

  // The ortho frustum shows what the perspective view framed (the fitted radius).
  sizeOrtho() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    const half = 1.1 * (this.radius ?? 1.2);
    const aspect = w / h;
    Object.assign(this.ortho, { left: -half * aspect, right: half * aspect, top: half, bottom: -half });
    this.ortho.updateProjectionMatrix();
  }

  // Tick labels in metres along the bottom and left edges of an orthographic view: the
  // world axis that runs along each screen direction, at round steps.
  updateMetric() {
    const m = this.metric;
    if (!m || m.hidden || !this.camera.isOrthographicCamera) return;
    const cam = this.camera;
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    const right = new THREE.Vector3(1, 0, 0).applyQuaternion(cam.quaternion);
    const up = new THREE.Vector3(0, 1, 0).applyQuaternion(cam.quaternion);
    const names = ['x', 'y', 'z'];
    const major = (v) => { const a = [Math.abs(v.x), Math.abs(v.y), Math.abs(v.z)]; const i = a.indexOf(Math.max(...a)); return { i, sign: Math.sign(v.getComponent(i)) }; };
    const hx = major(right);
    const vy = major(up);
    const at = (sx, sy) => new THREE.Vector3(sx, sy, 0).unproject(cam);
    const labels = [];
    const axis = (dirInfo, along) => {
      const a = at(-1, -1).getComponent(dirInfo.i);
      const b = (along === 'h' ? at(1, -1) : at(-1, 1)).getComponent(dirInfo.i);
      const lo = Math.min(a, b);
      const hi = Math.max(a, b);
      const step = niceStep((hi - lo) / 6);
      for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) {
        const f = (v - a) / (b - a);
        const text = `${+v.toFixed(3)}`;
        labels.push(along === 'h'
          ? { x: f * w, y: h - 4, text, cls: 'h' }
          : { x: 4, y: h - f * h, text, cls: 'v' });
      }
      labels.push(along === 'h'
        ? { x: w / 2, y: h - 18, text: `${names[dirInfo.i]} [m] ${dirInfo.sign > 0 ? '→' : '←'}`, cls: 'h name' }
        : { x: 4, y: 14, text: `${names[dirInfo.i]} [m] ${dirInfo.sign > 0 ? '↑' : '↓'}`, cls: 'v name' });
    };
    axis(hx, 'h');
    axis(vy, 'v');
    m.replaceChildren(...labels.map((l) => {
      const e = document.createElement('span');
      e.className = `tick ${l.cls}`;
      e.textContent = l.text;
      e.style.left = `${l.x}px`;
      e.style.top = `${l.y}px`;
      return e;
    }));
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame((now) => this.frame(now));
  }

  frame(now) {
    this.pending = false;
    let again = false;
    for (const fn of this.animators) again = fn(now) || again;
    this.renderer.render(this.scene, this.camera);
    this.updateTriad();
    this.updateTargetHint();
    this.updateMetric();
    const r = this.renderer.info.render;
    this.lastInfo = { points: r.points, triangles: r.triangles, lines: r.lines, calls: r.calls, frames: this.lastInfo.frames + 1 };
    if (again) this.requestRender();
  }

  // fn(now) runs before each render; return true to keep rendering (playback).
  addAnimator(fn) {
    this.animators.add(fn);
    this.requestRender();
    return () => this.animators.delete(fn);
  }

  setGround(z) {
    this.groundZ = z;
    this.ground.position.z = z;
    this.target.position.z = Math.max(this.target.position.z, z);
    this.requestRender();
  }

  setTarget(p) {
    if (!p) {
      this.target.visible = false;
    } else {
      this.target.position.set(p[0], p[1], p[2]);
      this.target.visible = true;
    }
    this.requestRender();
  }

  setVisible(what, visible) {
    const o = what === 'ground' ? this.ground : what === 'target' ? this.target : this.overlays.get(what);
    if (o) o.visible = visible;
    this.requestRender();
  }

  // A named object in the scene, replacing (and disposing) any previous one.
  setOverlay(name, object) {
    const old = this.overlays.get(name);
    if (old) {
      this.scene.remove(old);
      disposeTree(old);
    }
    if (object) {
      this.scene.add(object);
      this.overlays.set(name, object);
    } else {
      this.overlays.delete(name);
    }
    this.requestRender();
  }

  add(object) {
    this.scene.add(object);
    this.requestRender();
  }

  setFocus(point, radius) {
    this.focus.copy(point);
    if (radius) this.radius = radius;
  }

  // Aims the presets at a box (THREE.Box3) so all of it is in view. Callers clamp the
  // box (camera_fit.js) so a far target never leaves the robot a speck.
  fit(box) {
    if (box.isEmpty()) return;
    const size = box.getSize(new THREE.Vector3());
    this.setFocus(box.getCenter(new THREE.Vector3()), Math.max(0.5, 0.55 * size.length()));
    this.home = { focus: this.focus.clone(), radius: this.radius };
  }

  // Back to the last fitted box (the F key).
  reframe() {
    if (this.home) {
      this.focus.copy(this.home.focus);
      this.radius = this.home.radius;
    }
    this.setPreset(this.lastPreset ?? 'oblique');
  }

  setPreset(name) {
    const d = PRESETS[name];
    if (!d) throw new Error(`no camera preset '${name}'`);
    if (!name.startsWith('along-')) this.setOrthographic(false);  // the ordinary views are perspective
    this.lastPreset = name;
    const dir = new THREE.Vector3(...d).normalize();
    const dist = (this.radius ?? 1.2) * 2.6;
    this.controls.target.copy(this.focus);
    this.camera.position.copy(this.focus).addScaledVector(dir, dist);
    this.camera.lookAt(this.focus);
    this.fitClipPlanes();
    this.controls.update();
    this.requestRender();
    this.onCameraEnd?.();
  }

  // Near and far planes around what is framed, so nothing framed is clipped away.
  fitClipPlanes() {
    const dist = this.camera.position.distanceTo(this.controls.target);
    const r = Math.max(this.radius ?? 1.2, 1);
    this.camera.near = Math.max(0.005, Math.min(0.05, dist / 500));
    this.camera.far = Math.max(100, 4 * (dist + r));
    this.camera.updateProjectionMatrix();
  }

  // [px, py, pz, tx, ty, tz]: camera position and orbit target (for the address).
  cameraState() {
    const p = this.camera.position;
    const t = this.controls.target;
    return [p.x, p.y, p.z, t.x, t.y, t.z];
  }

  setCameraState(v) {
    if (!Array.isArray(v) || v.length !== 6 || !v.every(Number.isFinite)) return false;
    this.camera.position.set(v[0], v[1], v[2]);
    this.controls.target.set(v[3], v[4], v[5]);
    this.focus.set(v[3], v[4], v[5]);
    this.camera.lookAt(this.controls.target);
    this.fitClipPlanes();
    this.controls.update();
    this.requestRender();
    return true;
  }

  setTheme(name) {
    const t = THEMES[name] ?? THEMES.light;
    this.renderer.setClearColor(t.clear);
    this.groundPlane.material.color.setHex(t.ground);
    const colors = this.grid.geometry.getAttribute('color');
    // GridHelper bakes its colours per vertex: rebuild it in the theme's colours.
    if (colors) {
      const fresh = new THREE.GridHelper(12, 24, ...t.grid);
      colors.array.set(fresh.geometry.getAttribute('color').array);
      colors.needsUpdate = true;
      fresh.geometry.dispose();
      fresh.material.dispose();
    }
    this.requestRender();
  }

  // x (red), y (green), z (blue) of the world as seen from the camera, bottom left.
  makeTriad() {
    const svg = document.createElementNS(SVG_NS, 'svg');
    svg.setAttribute('class', 'axes-triad');
    svg.setAttribute('id', 'axes-triad');
    svg.setAttribute('viewBox', '-40 -40 80 80');
    svg.setAttribute('role', 'img');
    svg.setAttribute('aria-label', 'world axes: x red, y green, z blue');
    const axes = [['x', '#dc2626'], ['y', '#16a34a'], ['z', '#2563eb']].map(([name, color]) => {
      const line = document.createElementNS(SVG_NS, 'line');
      line.setAttribute('x1', '0');
      line.setAttribute('y1', '0');
      line.setAttribute('stroke', color);
      line.setAttribute('stroke-width', '3');
      line.setAttribute('stroke-linecap', 'round');
      const label = document.createElementNS(SVG_NS, 'text');
      label.textContent = name;
      label.setAttribute('fill', color);
      label.setAttribute('text-anchor', 'middle');
      label.setAttribute('dominant-baseline', 'central');
      svg.append(line, label);
      return { name, line, label };
    });
    this.container.append(svg);
    return axes;
  }

  updateTargetHint() {
    const hint = this.targetHint;
    if (!hint) return;
    if (!this.target.visible) {
      hint.hidden = true;
      return;
    }
    const p = this.target.position.clone().project(this.camera);
    const behind = p.z > 1;
    if (!behind && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1) {
      hint.hidden = true;
      return;
    }
    // Direction from the view centre, flipped when the target is behind the camera.
    let x = behind ? -p.x : p.x;
    let y = behind ? -p.y : p.y;
    const k = 0.92 / Math.max(Math.abs(x), Math.abs(y), 1e-6);
    x *= k;
    y *= k;
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    const angle = Math.atan2(-y, x);
    const dist = Math.hypot(this.target.position.x, this.target.position.y);  // from the robot's base (the world origin)
    hint.hidden = false;
    hint.innerHTML = '';
    const arrow = document.createElement('span');
    arrow.className = 'arrow';
    arrow.textContent = '➜';
    arrow.style.transform = `rotate(${angle}rad)`;
    hint.append(arrow, document.createTextNode(` target ${dist < 10 ? dist.toFixed(1) : dist.toFixed(0)} m`));
    // kept whole inside the view
    const hw = hint.offsetWidth / 2 + 4;
    const hh = hint.offsetHeight / 2 + 4;
    hint.style.left = `${Math.min(w - hw, Math.max(hw, ((x + 1) / 2) * w))}px`;
    hint.style.top = `${Math.min(h - hh, Math.max(hh, ((1 - y) / 2) * h))}px`;
  }

  updateTriad() {
    if (!this.triad) return;
    const inv = this.camera.quaternion.clone().invert();
    const dirs = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
    this.triad.forEach((a, i) => {
      const d = dirs[i].applyQuaternion(inv);  // the axis in camera coordinates
      const x = 26 * d.x;
      const y = -26 * d.y;
      a.line.setAttribute('x2', x.toFixed(1));
      a.line.setAttribute('y2', y.toFixed(1));
      a.label.setAttribute('x', (x * 1.3).toFixed(1));
      a.label.setAttribute('y', (y * 1.3).toFixed(1));
    });
  }

  // A PNG of the current view.
  screenshot() {
    this.renderer.render(this.scene, this.camera);
    return new Promise((resolve, reject) =>
      this.renderer.domElement.toBlob((b) => (b ? resolve(b) : reject(new Error('the canvas gave no image'))), 'image/png'));
  }
}

// 1, 2 or 5 times a power of ten, at least x.
export function niceStep(x) {
  if (!(x > 0) || !Number.isFinite(x)) return 1;
  const p = 10 ** Math.floor(Math.log10(x));
  for (const k of [1, 2, 5, 10]) if (k * p >= x) return k * p;
  return 10 * p;
}

export function disposeTree(object) {
  object.traverse((o) => {
    o.geometry?.dispose?.();
    const m = o.material;
    if (Array.isArray(m)) m.forEach((x) => x.dispose?.());
    else m?.dispose?.();
  });
}

export const PRESET_NAMES = ['front', 'side', 'top', 'oblique'];
