// Sparse reachable maps: the build form, the job's progress bar with ETA and cancel, the
// point cloud straight from the float32 buffer, colouring, the slab cross-section and
// downloads. Points are drawn in the chain base link's frame as the server stores them.
import * as THREE from 'three';
import { waitForJob } from './api.js';
import { decodePoints, formatBytes, parsePly } from './buffers.js';
import { colorize, LOCAL_QUANTITIES, pointQuantity, valueRange, viridis, cssColor } from './colormap.js';
import { el, SpecForm } from './dom.js';
import { describeError } from './errors.js';
import { formatCount, formatEta, formatNumber, formatPercent } from './format.js';
import { axisExtent, countInSlab, slabBounds } from './slab.js';

const SERVER_QUANTITIES = { manipulability: 'manipulability (server)', joint_margin: 'joint-limit margin (server)' };

export class SrmPanel {
  constructor(root, { api, viewer, links, joints, getPose, getConfiguration, onMap, onHideRobot, onSlab }) {
    this.api = api;
    this.viewer = viewer;
    this.getPose = getPose;  // link name -> {p, q} of the current configuration
    this.getConfiguration = getConfiguration;  // {joint: rad} of the sliders
    this.onMap = onMap;
    this.onSlab = onSlab;  // (planes | null): the slab's two world planes while it is shown
    this.map = null;
    this.positions = null;
    this.points = null;
    this.job = null;
    this.abort = null;

    const linkOptions = links.map((l) => l.name);
    this.form = new SpecForm([
      { name: 'chain_base', label: 'chain base', type: 'select', options: linkOptions },
      { name: 'chain_tip', label: 'chain tip', type: 'select', options: linkOptions },
      { name: 'samples', label: 'samples', type: 'integer', min: 1, required: true },
      { name: 'seed', label: 'seed', type: 'integer', min: 0 },
      { name: 'mode', label: 'collision model', type: 'select', options: [{ value: 'proxy', label: 'proxies' }, { value: 'mesh', label: 'shell meshes' }] },
      { name: 'use_pose', label: 'other joints at the slider pose', type: 'checkbox', skip: true },
    ], { id: 'srm-form' });
    this.form.fill({ chain_base: 'Torso', chain_tip: 'rightHandGrasp', samples: 100000, seed: 1, mode: 'proxy' });
    this.active = el('select', { multiple: true, size: 5, id: 'srm-active', name: 'active_joints', dataset: { field: 'active_joints' } },
      ...joints.map((j) => el('option', { value: j.name, text: j.name })));
    this.activeError = el('div', { class: 'field-error', role: 'alert', id: 'srm-active-error' });
    this.active.setAttribute('aria-describedby', 'srm-active-error');

    this.buildBtn = el('button', { type: 'button', id: 'srm-build', class: 'primary', text: 'Build map', onclick: () => this.build() });
    this.cancelBtn = el('button', { type: 'button', id: 'srm-cancel', text: 'Cancel', disabled: true, onclick: () => this.cancel() });
    this.progress = el('progress', { id: 'srm-progress', max: 1, value: 0 });
    this.progressText = el('span', { class: 'progress-text', id: 'srm-progress-text' });
    this.existing = el('select', { id: 'srm-existing', onchange: (e) => e.target.value && this.load(e.target.value) });
    this.info = el('div', { class: 'info', id: 'srm-info' });

    this.colorSel = el('select', { id: 'srm-color', onchange: () => this.recolor() },
      ...Object.entries({ ...LOCAL_QUANTITIES, ...SERVER_QUANTITIES }).map(([v, t]) => el('option', { value: v, text: t })));
    this.colorSel.value = 'z';
    this.legend = el('div', { class: 'legend', id: 'srm-legend' });
    this.sizeInput = el('input', { type: 'range', min: 1, max: 8, step: 0.5, value: 2, id: 'srm-size', 'aria-label': 'point size [px]',
      oninput: () => { if (this.points) { this.points.material.size = Number(this.sizeInput.value); this.viewer.requestRender(); } } });
    // See-through by default: an opaque cloud of 100k points hides the arm inside it.
    this.opacityInput = el('input', { type: 'range', min: 0.05, max: 1, step: 0.05, value: 0.5, id: 'srm-opacity',
      'aria-label': 'point opacity', oninput: () => this.applyMaterial() });
    this.subsampleSel = el('select', { id: 'srm-subsample', onchange: () => this.applySubsample() },
      ...[1, 2, 5, 10, 20, 50].map((k) => el('option', { value: k, text: k === 1 ? 'every point' : `every ${k}th point` })));
    this.hideRobot = el('input', { type: 'checkbox', id: 'srm-hide-robot', onchange: () => onHideRobot?.(this.hideRobot.checked) });

    // slab
    this.slabOn = el('input', { type: 'checkbox', id: 'slab-on', onchange: () => this.applySlab() });
    this.slabAxis = el('select', { id: 'slab-axis', onchange: () => this.onAxis() }, ...['x', 'y', 'z'].map((a) => el('option', { value: a, text: a })));
    this.slabAxis.value = 'y';
    this.slabCenter = el('input', { type: 'range', id: 'slab-center', min: -1, max: 1, step: 'any', value: -0.215, oninput: () => this.applySlab() });
    this.slabCenterNum = el('input', { type: 'number', id: 'slab-center-num', step: 0.001, value: -0.215,
      onchange: () => { this.slabCenter.value = this.slabCenterNum.value; this.applySlab(); } });
    this.slabThick = el('input', { type: 'number', id: 'slab-thickness', step: 0.001, min: 0, value: 0.01, onchange: () => this.applySlab(),
      'aria-describedby': 'slab-error' });
    this.slabInfo = el('div', { class: 'info', id: 'slab-info' });
    this.slabError = el('div', { class: 'field-error', id: 'slab-error', role: 'alert' });
    const fig2 = el('button', { type: 'button', id: 'slab-fig2', text: 'Fig. 2 slab', title: 'y in [-0.22, -0.21], viewed along y',
      onclick: () => this.setSlab('y', -0.215, 0.01, true) });
    const along = el('button', { type: 'button', text: 'view along axis', onclick: () => this.viewAlong(this.slabAxis.value) });

    this.downloads = el('div', { class: 'downloads', id: 'srm-downloads' });

    root.append(
      this.form.element,
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'active joints (none: the whole chain)' }), this.active),
      this.activeError,
      el('div', { class: 'row' }, this.buildBtn, this.cancelBtn),
      el('div', { class: 'row' }, this.progress, this.progressText),
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'or show a stored map' }), this.existing),
      this.info,
      el('h4', { text: 'Display' }),
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'colour by' }), this.colorSel),
      this.legend,
      el('div', { class: 'spec-form' },
        el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'point size' }), this.sizeInput),
        el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'opacity' }), this.opacityInput),
        el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'subsample' }), this.subsampleSel),
        el('label', { class: 'field field-checkbox' }, el('span', { class: 'field-label', text: 'hide the robot' }), this.hideRobot)),
      el('h4', { text: 'Cross-section (slab)' }),
      el('div', { class: 'row' }, el('label', {}, this.slabOn, ' show only the slab'), el('label', {}, 'axis ', this.slabAxis)),
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'centre [m]' }), this.slabCenter, this.slabCenterNum),
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'thickness [m]' }), this.slabThick), this.slabError,
      el('div', { class: 'row' }, fig2, along),
      this.slabInfo,
      this.downloads);
    this.refreshList();
  }

  async refreshList() {
    try {
      const { maps } = await this.api.get('srm');
      const done = maps.filter((m) => m.state === 'done');
      this.existing.replaceChildren(el('option', { value: '', text: done.length ? `— ${done.length} stored —` : '— none stored —' }),
        ...done.map((m) => el('option', { value: m.id, text: `${m.id.slice(0, 8)} ${m.params?.chain_tip ?? ''} ${formatCount(m.params?.samples ?? 0)}` })));
      if (this.map) this.existing.value = this.map.id;
    } catch (e) {
      this.info.textContent = describeError(e);
    }
  }

  request() {
    const body = this.form.value();
    const active = [...this.active.selectedOptions].map((o) => o.value);
    if (active.length) body.active_joints = active;
    if (this.form.inputs.get('use_pose').checked && this.getConfiguration) {
      const q = this.getConfiguration();
      for (const j of active) delete q[j];
      if (Object.keys(q).length) body.static_values = q;
    }
    return body;
  }

  setBusy(busy) {
    this.buildBtn.disabled = busy;
    this.cancelBtn.disabled = !busy;
  }

  async build() {
    let body;
    this.activeError.textContent = '';
    this.active.classList.remove('invalid');
    this.active.removeAttribute('aria-invalid');
    try {
      body = this.request();
    } catch {
      return;  // shown next to its field
    }
    this.setBusy(true);
    this.progress.value = 0;
    this.progressText.textContent = 'submitting…';
    this.abort = new AbortController();
    try {
      const job = await this.api.post('srm', body, { signal: this.abort.signal });
      this.job = job;
      const end = await waitForJob(this.api, job.id, { signal: this.abort.signal, onProgress: (j) => this.showProgress(j) });
      if (end.state !== 'done') {
        this.progressText.textContent = end.state === 'cancelled' ? 'cancelled' : `failed: ${end.error ?? ''}`;
        return;
      }
      await this.load(job.id);
    } catch (e) {
      const name = this.form.showError(e, ['active_joints', 'static_values']);
      if (name === 'active_joints' || name === 'static_values') {
        this.activeError.textContent = e.detail;
        this.active.classList.add('invalid');
        this.active.setAttribute('aria-invalid', 'true');
      }
      this.progressText.textContent = `not built: ${describeError(e)}`;
    } finally {
      this.job = null;
      this.setBusy(false);
      this.refreshList();
    }
  }

  showProgress(job) {
    this.progress.value = job.progress ?? 0;
    const eta = job.state === 'running' ? `, ETA ${formatEta(job.eta_s)}` : '';
    this.progressText.textContent = `${job.state} ${formatPercent(job.progress)}${job.stage ? ` (${job.stage})` : ''}${eta}`;
  }

  async cancel() {
    if (!this.job) return;
    try {
      await this.api.post(`jobs/${this.job.id}/cancel`, {});
    } catch (e) {
      this.progressText.textContent = describeError(e);
    }
  }

  // Loads a built map: metadata, then the float32 points.
  async load(id) {
    try {
      this.progressText.textContent = 'loading points…';
      const meta = await this.api.get(`srm/${id}`);
      const buf = await this.api.binary(`srm/${id}/points`, undefined, {
        onProgress: (n, total) => {
          if (total) this.progress.value = n / total;
          this.progressText.textContent = `loading points… ${formatBytes(n, total)}`;
        },
      });
      this.map = meta;
      this.positions = decodePoints(buf);
      this.serverValues = new Map();
      this.drawPoints();
      const s = meta.result?.summary;
      const n = this.positions.length / 3;
      this.info.textContent = `map ${id}: ${formatCount(n)} points in frame ${s?.frame ?? meta.params?.chain_base}, ` +
        `${formatCount(meta.result?.tried ?? 0)} tried, acceptance ${formatPercent(s?.counts?.acceptance)}, ` +
        `${formatNumber(meta.result?.seconds, 2)} s`;
      this.info.dataset.points = String(n);
      this.progress.value = 1;
      this.progressText.textContent = 'done';
      this.existing.value = id;
      this.showDownloads();
      this.onAxis(false);
      await this.recolor();
      this.onMap?.(meta, this.positions);
    } catch (e) {
      this.info.textContent = describeError(e);
    }
  }

  drawPoints() {
    const geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.BufferAttribute(this.positions, 3));
    const n = this.positions.length / 3;
    geom.setAttribute('color', new THREE.BufferAttribute(new Uint8Array(n * 3), 3, true));
    geom.computeBoundingSphere();
    const mat = new THREE.PointsMaterial({ size: Number(this.sizeInput.value), sizeAttenuation: false, vertexColors: true });
    this.points = new THREE.Points(geom, mat);
    this.points.name = 'srm-points';
    this.applyMaterial(false);
    this.applySubsample(false);
    const group = new THREE.Group();
    group.add(this.points);
    this.placeInBase(group);
    this.viewer.setOverlay('srm', group);
    this.applySlab();
  }

  applyMaterial(render = true) {
    if (!this.points) return;
    const m = this.points.material;
    const a = Number(this.opacityInput.value);
    m.opacity = a;
    m.transparent = a < 1;
    m.depthWrite = a >= 1;  // see-through points must not hide each other (or the arm)
    m.needsUpdate = true;
    if (render) this.viewer.requestRender();
  }

  // Every k-th point through an index: the GPU skips the rest, the data stays whole.
  applySubsample(render = true) {
    if (!this.points) return;
    const k = Math.max(1, Number(this.subsampleSel.value) || 1);
    const g = this.points.geometry;
    const n = this.positions.length / 3;
    if (k === 1) g.setIndex(null);
    else {
      const idx = new Uint32Array(Math.ceil(n / k));
      for (let i = 0, j = 0; i < n; i += k, ++j) idx[j] = i;
      g.setIndex(new THREE.BufferAttribute(idx, 1));
    }
    this.points.userData.drawn = k === 1 ? n : Math.ceil(n / k);
    if (render) this.viewer.requestRender();
  }

  // The map's frame is its chain base link: place the cloud at that link's current pose.
  placeInBase(group = this.viewer.overlays.get('srm')) {
    if (!group || !this.map) return;
    const pose = this.getPose(this.map.params?.chain_base);
    if (pose) {
      group.position.set(...pose.p);
      group.quaternion.set(pose.q[1], pose.q[2], pose.q[3], pose.q[0]);
    }
    this.viewer.requestRender();
  }

  async quantityValues(name) {
    if (name in LOCAL_QUANTITIES) return pointQuantity(this.positions, name);
    if (!this.serverValues.has(name)) {
      const buf = await this.api.binary(`srm/${this.map.id}/points.ply`, { color: name });
      const ply = parsePly(buf);
      if (ply.count * 3 !== this.positions.length) throw new Error('the PLY and the point buffer differ in size');
      this.serverValues.set(name, ply.column('value'));
    }
    return this.serverValues.get(name);
  }

  async recolor() {
    if (!this.points) return;
    const name = this.colorSel.value;
    try {
      this.legend.textContent = 'colouring…';
      const values = await this.quantityValues(name);
      const range = valueRange(values);
      const attr = this.points.geometry.getAttribute('color');
      attr.array.set(colorize(values, range));
      attr.needsUpdate = true;
      this.viewer.requestRender();
      this.legend.replaceChildren(
        el('span', { text: formatNumber(range.min, 3) }),
        el('span', { class: 'ramp', style: `background: linear-gradient(to right, ${[0, 0.25, 0.5, 0.75, 1].map((t) => cssColor(viridis(t))).join(', ')})` }),
        el('span', { text: formatNumber(range.max, 3) }));
    } catch (e) {
      this.legend.textContent = describeError(e);
    }
  }

  onAxis(apply = true) {
    if (!this.positions) return;
    const axis = ['x', 'y', 'z'].indexOf(this.slabAxis.value);
    const [lo, hi] = axisExtent(this.positions, axis);
    this.slabCenter.min = String(lo);
    this.slabCenter.max = String(hi);
    if (apply) this.applySlab();
  }

  setSlab(axis, center, thickness, on) {
    this.slabAxis.value = axis;
    this.onAxis(false);
    this.slabCenter.value = String(center);
    this.slabThick.value = String(thickness);
    this.slabOn.checked = on;
    this.applySlab();
    if (on) this.viewAlong(axis);
  }

  // The cross-section as the paper draws it: orthographic, along the slab's axis, metric axes.
  viewAlong(axis) {
    this.viewer.setOrthographic(true);
    this.viewer.setPreset(`along-${axis}`);
    this.applySlab();
  }

  // Clipping planes on the points material: the GPU hides what lies outside the slab,
  // so even a million points stay interactive.
  applySlab() {
    this.slabCenterNum.value = this.slabCenter.value;
    if (!this.points) return;
    let b;
    this.slabError.textContent = '';
    this.slabThick.classList.remove('invalid');
    this.slabThick.removeAttribute('aria-invalid');
    try {
      if (this.slabThick.validity?.badInput) throw new Error('slab thickness is not a number');
      b = slabBounds({ axis: this.slabAxis.value, center: this.slabCenter.value, thickness: this.slabThick.value });
    } catch (e) {
      this.slabError.textContent = e.message;
      this.slabThick.classList.add('invalid');
      this.slabThick.setAttribute('aria-invalid', 'true');
      this.slabInfo.textContent = '';
      return;
    }
    const mat = this.points.material;
    if (this.slabOn.checked) {
      const group = this.viewer.overlays.get('srm');
      group.updateMatrixWorld(true);
      const n = new THREE.Vector3().setComponent(b.axisIndex, 1);
      const lo = new THREE.Plane(n.clone(), -b.min);
      const hi = new THREE.Plane(n.clone().negate(), b.max);
      lo.applyMatrix4(group.matrixWorld);
      hi.applyMatrix4(group.matrixWorld);
      mat.clippingPlanes = [lo, hi];
      mat.depthTest = false;  // the slab shows through the robot, as in a cross-section plot
      this.onSlab?.([lo, hi]);
      this.slabShown = true;
      const count = countInSlab(this.positions, b.axisIndex, b.min, b.max);
      this.slabInfo.textContent = `${formatCount(count)} points with ${this.slabAxis.value} in [${b.min.toFixed(3)}, ${b.max.toFixed(3)}] m`;
      this.slabInfo.dataset.count = String(count);
    } else {
      mat.clippingPlanes = [];
      mat.depthTest = true;
      this.slabInfo.textContent = '';
      if (this.slabShown) {
        this.onSlab?.(null);
        this.viewer.setOrthographic(false);
      }
      this.slabShown = false;
    }
    mat.needsUpdate = true;
    this.viewer.requestRender();
    this.showDownloads();
  }

  showDownloads() {
    if (!this.map) return;
    const id = this.map.id;
    this.downloads.replaceChildren(
      el('span', { text: 'download: ' }),
      el('a', { href: this.api.url(`srm/${id}/points.ply`, { color: this.colorSel.value in SERVER_QUANTITIES ? this.colorSel.value : 'manipulability' }), download: `srm-${id}.ply`, id: 'srm-dl-ply', text: 'PLY' }),
      ' · ',
      el('a', { href: this.api.url(`srm/${id}/points.csv`), download: `srm-${id}.csv`, id: 'srm-dl-csv', text: 'CSV' }),
      ' · ',
      el('a', { href: this.api.url(`srm/${id}/slice`, this.sliceQuery()), download: `srm-${id}-slice.json`, id: 'srm-dl-slice', text: 'slab (JSON)' }));
  }

  sliceQuery() {
    let b;
    try {
      b = slabBounds({ axis: this.slabAxis.value, center: this.slabCenter.value, thickness: this.slabThick.value });
    } catch {
      return { axis: this.slabAxis.value };
    }
    return { axis: this.slabAxis.value, min: b.min, max: b.max };
  }
}
