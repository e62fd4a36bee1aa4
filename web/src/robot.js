// The robot in the scene: one group per link, holding its shell meshes (visual set) and
// its collision proxies (boxes, cylinders, spheres and meshes). Link poses come from the
// server (FK or trajectory frames); this module only places what it is given.
import * as THREE from 'three';
import { meshArrays } from './buffers.js';

const SHELL_COLOR = 0xb8c0cc;
const PROXY_COLOR = 0x60a5fa;
const HIT_COLOR = 0xef4444;

function shapeGeometry(shape, buffer, cache) {
  switch (shape.type) {
    case 'box': {
      const [x, y, z] = shape.half_extents;
      return new THREE.BoxGeometry(2 * x, 2 * y, 2 * z);
    }
    case 'cylinder': {
      const g = new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 24);
      g.rotateX(Math.PI / 2);  // three's cylinders run along y, URDF's along z
      return g;
    }
    case 'sphere':
      return new THREE.SphereGeometry(shape.radius, 20, 14);
    case 'mesh': {
      const key = shape.mesh.vertex_offset;
      if (!cache.has(key)) {
        const { positions, indices } = meshArrays(buffer, shape.mesh);
        const g = new THREE.BufferGeometry();
        g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
        g.setIndex(new THREE.BufferAttribute(indices, 1));
        g.computeVertexNormals();
        g.computeBoundingSphere();
        cache.set(key, g);
      }
      return cache.get(key);
    }
    default:
      return null;
  }
}

// index: GET api/robot/meshes?set=...; buffer: the matching meshes.bin ArrayBuffer.
// Returns Map(link name -> THREE.Group of that link's shapes), with one material per link.
export function buildLinkShapes(index, buffer, { color, opacity = 1 }) {
  const cache = new Map();
  const out = new Map();
  for (const link of index.links ?? []) {
    if (!link.shapes?.length) continue;
    const material = new THREE.MeshStandardMaterial({
      color, roughness: 0.65, metalness: 0.05, transparent: opacity < 1, opacity, depthWrite: opacity >= 1,
    });
    const g = new THREE.Group();
    g.name = link.name;
    g.userData.material = material;
    for (const s of link.shapes) {
      const geom = shapeGeometry(s, buffer, cache);
      if (!geom) continue;
      const m = new THREE.Mesh(geom, material);
      m.position.set(...s.xyz);
      const [w, x, y, z] = s.quat_wxyz;
      m.quaternion.set(x, y, z, w);
      m.userData.link = link.name;
      g.add(m);
    }
    out.set(link.name, g);
  }
  return out;
}

export class RobotView {
  constructor(linkNames) {
    this.group = new THREE.Group();
    this.group.name = 'robot';
    this.links = new Map();  // name -> {frame, visual, collision}
    for (const name of linkNames) {
      const frame = new THREE.Group();
      frame.name = `link:${name}`;
      this.group.add(frame);
      this.links.set(name, { frame, visual: null, collision: null });
    }
    this.display = 'visual';
    this.colliding = new Set();
    this.hasShells = false;  // until the shells arrive, 'visual' shows the proxies
    this.lod = false;
    this.hidden = new Set();  // links the scene tree has switched off
  }

  // kind: 'visual' | 'collision'
  setShapes(kind, shapes) {
    for (const [name, g] of shapes) {
      const l = this.links.get(name);
      if (!l) continue;
      if (l[kind]) l.frame.remove(l[kind]);
      l[kind] = g;
      l.frame.add(g);
      if (this.clipping) g.userData.material.clippingPlanes = this.clipping;
    }
    if (kind === 'visual') this.hasShells = true;
    this.applyDisplay();
  }

  // 'visual' (shells), 'collision' (proxies) or 'both' (shells see-through over proxies).
  setDisplay(display) {
    if (!['visual', 'collision', 'both'].includes(display)) throw new Error(`display must be visual, collision or both`);
    this.display = display;
    this.applyDisplay();
  }

  // What is drawn now: 'visual' before the shells arrive draws the proxies (a tunnel
  // brings the 10 MB of shells seconds after the 0.3 MB of proxies).
  get shown() {
    return this.display === 'visual' && (!this.hasShells || this.lod) ? 'collision' : this.display;
  }

  // Level of detail: while the camera moves, 'visual' draws the proxies (a software
  // renderer orbits them about twice as fast as the 271k-triangle shells).
  setLod(on) {
    if (this.lod === on) return;
    this.lod = on;
    this.applyDisplay();
  }

  applyDisplay() {
    const both = this.display === 'both';
    const shown = this.shown;
    for (const [name, l] of this.links) {
      l.frame.visible = !this.hidden.has(name);
      if (l.visual) {
        l.visual.visible = shown !== 'collision';
        const m = l.visual.userData.material;
        m.transparent = both;
        m.opacity = both ? 0.3 : 1;
        m.depthWrite = !both;
        m.needsUpdate = true;
      }
      if (l.collision) l.collision.visible = shown !== 'visual';
    }
    this.applyColors();
  }

  // Clipping planes on every link material (null: none): the slab view cuts the robot.
  setClipping(planes) {
    for (const l of this.links.values())
      for (const g of [l.visual, l.collision]) {
        const m = g?.userData.material;
        if (!m) continue;
        m.clippingPlanes = planes ?? [];
        m.needsUpdate = true;
      }
    this.clipping = planes;
  }

  // Per-link visibility (the scene tree).
  setLinkVisible(name, visible) {
    if (visible) this.hidden.delete(name);
    else this.hidden.add(name);
    this.applyDisplay();
  }

  // poses: Map(name -> {p, q: [w, x, y, z]}); links not in it keep their pose.
  applyPoses(poses) {
    for (const [name, pose] of poses) {
      const l = this.links.get(name);
      if (!l) continue;
      l.frame.position.set(pose.p[0], pose.p[1], pose.p[2]);
      l.frame.quaternion.set(pose.q[1], pose.q[2], pose.q[3], pose.q[0]);
    }
    this.group.updateMatrixWorld(true);
  }

  // Colours the links in self-collision.
  setColliding(names) {
    this.colliding = new Set(names);
    this.applyColors();
  }

  applyColors() {
    for (const [name, l] of this.links) {
      const hit = this.colliding.has(name);
      l.visual?.userData.material.color.setHex(hit ? HIT_COLOR : SHELL_COLOR);
      l.collision?.userData.material.color.setHex(hit ? HIT_COLOR : PROXY_COLOR);
      if (l.visual) l.visual.userData.material.emissive?.setHex(hit ? 0x550000 : 0x000000);
    }
  }

  linkWorldPosition(name) {
    const l = this.links.get(name);
    return l ? l.frame.getWorldPosition(new THREE.Vector3()) : null;
  }

  bounds() {
    return new THREE.Box3().setFromObject(this.group);
  }
}

export const SET_COLORS = { visual: SHELL_COLOR, collision: PROXY_COLOR };
