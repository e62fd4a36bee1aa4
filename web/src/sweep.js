// Throwability sweeps: the grid form, the sweep job's progress with cancel, and the
// results drawn on the floor around the robot, one quad per target coloured by a column
// (margin or landing error; grey without a plan). Hover shows a cell's numbers; a click
// re-plans that cell on the server exactly as the sweep did and loads the plan (and its
// simulation) in the plan and simulation panels.
import * as THREE from 'three';
import { waitForJob } from './api.js';
import { cssColor, viridis } from './colormap.js';
import { el, SpecForm } from './dom.js';
import { ApiError, describeError } from './errors.js';
import { formatCount, formatEta, formatNumber, formatPercent } from './format.js';
import { cellOfTriangle, cellSummary, gridCells, gridField, quadColors, quadPositions, sweepColors, SWEEP_COLUMNS } from './sweep_map.js';

const FIELDS = [
  { name: 'x_min', label: 'x min [m]', type: 'number', required: true, skip: true },
  { name: 'x_max', label: 'x max [m]', type: 'number', required: true, skip: true },
  { name: 'x_n', label: 'x targets', type: 'integer', min: 1, required: true, skip: true },
  { name: 'y_min', label: 'y min [m]', type: 'number', required: true, skip: true },
  { name: 'y_max', label: 'y max [m]', type: 'number', required: true, skip: true },
  { name: 'y_n', label: 'y targets', type: 'integer', min: 1, required: true, skip: true },
  { name: 'monte_carlo', label: 'Monte Carlo runs per target', type: 'integer', min: 0, max: 1000 },
  { name: 'radius', label: 'hit radius [m]', type: 'number', placeholder: '0.1' },
  { name: 'seed', label: 'seed', type: 'integer', placeholder: '1' },
  { name: 'max_candidates', label: 'max candidates per target', type: 'integer', min: 1, skip: true },
  { name: 'simulate', label: 'simulate each plan', type: 'checkbox' },
  { name: 'use_plan_form', label: "the plan form's request as the template", type: 'checkbox', skip: true },
];
const DONE_STATES = ['done', 'failed', 'cancelled', 'interrupted'];

export class SweepPanel {
  constructor(root, { api, viewer, say, getPlanRequest, getSrm, onSweep, onCellPlan, onDrawn }) {
    this.api = api;
    this.viewer = viewer;
    this.say = say ?? (() => {});
    this.getPlanRequest = getPlanRequest;  // the plan form's request (throws a FieldError when bad)
    this.getSrm = getSrm;  // the map chosen in the plan panel, or '' for the server's default
    this.onSweep = onSweep;  // (job): the sweep now shown (for the address)
    this.onCellPlan = onCellPlan;  // (plan, row, simulate): a clicked cell's plan, to show (and simulate)
    this.onDrawn = onDrawn;  // (cells): the map is drawn (to frame it)
    this.sweep = null;
    this.rows = null;
    this.mesh = null;
    this.job = null;
    this.abort = null;

    this.form = new SpecForm(FIELDS, { id: 'sweep-form' });
    this.form.fill({ x_min: 1.5, x_max: 3, x_n: 4, y_min: -0.5, y_max: 0.5, y_n: 3, monte_carlo: 0, max_candidates: 50, simulate: true });
    this.runBtn = el('button', { type: 'button', id: 'sweep-run', class: 'primary', text: 'Run sweep', onclick: () => this.run() });
    this.cancelBtn = el('button', { type: 'button', id: 'sweep-cancel', text: 'Cancel', disabled: true, onclick: () => this.cancel() });
    this.progress = el('progress', { id: 'sweep-progress', max: 1, value: 0 });
    this.progressText = el('span', { class: 'progress-text', id: 'sweep-progress-text', 'aria-live': 'polite' });
    this.existing = el('select', { id: 'sweep-existing', onchange: (e) => e.target.value && this.load(e.target.value).catch((err) => { this.info.textContent = describeError(err); }) });
    this.info = el('div', { class: 'info', id: 'sweep-info' });
    this.colorSel = el('select', { id: 'sweep-color', onchange: () => this.recolor() },
      ...Object.entries(SWEEP_COLUMNS).map(([v, c]) => el('option', { value: v, text: c.label })));
    this.legend = el('div', { class: 'legend', id: 'sweep-legend' });
    this.simulateCell = el('input', { type: 'checkbox', id: 'sweep-simulate-cell', checked: true });
    this.cellStatus = el('div', { class: 'info', id: 'sweep-cell-status', 'aria-live': 'polite' });
    this.downloads = el('div', { class: 'downloads', id: 'sweep-downloads' });
    root.append(
      this.form.element,
      el('div', { class: 'row' }, this.runBtn, this.cancelBtn),
      el('div', { class: 'row' }, this.progress, this.progressText),
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'or show a stored sweep' }), this.existing),
      this.info,
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'colour by' }), this.colorSel),
      this.legend,
      el('label', {}, this.simulateCell, ' simulate a clicked cell\'s plan'),
      this.cellStatus,
      this.downloads);

    // Hover and click on the floor map. A click is a press and release that did not move
    // (a drag orbits the camera).
    this.tip = el('div', { class: 'sweep-tip', id: 'sweep-tip', hidden: true });
    viewer.container.append(this.tip);
    const canvas = viewer.renderer.domElement;
    this.raycaster = new THREE.Raycaster();
    let down = null;
    canvas.addEventListener('pointerdown', (e) => {
      down = e.button === 0 ? [e.clientX, e.clientY] : null;
      this.tip.hidden = true;  // the view is about to move, or a cell to load
    });
    canvas.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 5) {
        const i = this.pick(e);
        if (i !== null) this.clickCell(i);
      }
      down = null;
    });
    canvas.addEventListener('pointermove', (e) => { if (!e.buttons) this.hover(e); });
    canvas.addEventListener('pointerleave', () => { this.tip.hidden = true; });
    new ResizeObserver(() => { this.tip.hidden = true; }).observe(viewer.container);  // placed for the old size
    this.refreshList();
  }

  async refreshList() {
    try {
      const { sweeps } = await this.api.get('sweeps');
      this.existing.replaceChildren(el('option', { value: '', text: sweeps.length ? `— ${sweeps.length} stored —` : '— none stored —' }),
        ...sweeps.map((s) => el('option', { value: s.id, text: `${s.id.slice(0, 8)} ${s.state} ${gridText(s.params)}` })));
      if (this.sweep) this.existing.value = this.sweep.id;
    } catch (e) {
      this.info.textContent = `sweeps: ${describeError(e)}`;
    }
  }

  body() {
    this.form.clearErrors();
    const raw = this.form.value();  // a FieldError is shown next to its field
    const num = (name, integer) => {
      const input = this.form.inputs.get(name);
      const spec = FIELDS.find((f) => f.name === name);
      const text = input.value.trim();
      if (input.validity?.badInput) return this.fieldError(name, 'is not a number');
      if (text === '') return spec.required ? this.fieldError(name, 'is required') : undefined;
      const v = Number(text);
      if (!Number.isFinite(v) || (integer && !Number.isInteger(v))) return this.fieldError(name, integer ? 'must be a whole number' : 'must be a number');
      return v;
    };
    const body = { ...raw };
    body.x = [num('x_min'), num('x_max'), num('x_n', true)];
    body.y = [num('y_min'), num('y_max'), num('y_n', true)];
    const request = this.form.inputs.get('use_plan_form').checked ? this.getPlanRequest() : {};
    const maxCandidates = num('max_candidates', true);
    if (maxCandidates !== undefined) request.max_candidates = maxCandidates;
    if (Object.keys(request).length) body.request = request;
    const srm = this.getSrm?.();
    if (srm) body.srm = srm;
    return body;
  }

  fieldError(name, message) {
    const e = new ApiError({ status: 0, error: 'invalid', detail: message, field: name });
    this.form.showError(e);
    throw e;
  }

  setBusy(busy) {
    this.runBtn.disabled = busy;
    this.cancelBtn.disabled = !busy;
  }

  async run() {
    let body;
    try {
      body = this.body();
    } catch (e) {
      this.progressText.textContent = `not started: ${describeError(e)}`;
      return;
    }
    this.setBusy(true);
    this.progress.value = 0;
    this.progressText.textContent = 'submitting…';
    try {
      const job = await this.api.post('sweeps', body);
      this.showProgress(job);
      this.onSweep?.(job);
      await this.follow(job);
    } catch (e) {
      const grid = e instanceof ApiError ? gridField(e.field, e.detail) : null;
      this.form.showError(grid ? new ApiError({ status: e.status, error: e.error, detail: e.detail, field: grid }) : e, ['request', 'srm']);
      this.progressText.textContent = `not run: ${describeError(e)}`;
      this.say(this.progressText.textContent, 'error');
    } finally {
      this.setBusy(false);
    }
  }

  // Follows a queued or running sweep to its end, then draws it.
  async follow(job) {
    this.job = job;
    this.setBusy(true);
    this.abort = new AbortController();
    try {
      const end = await waitForJob(this.api, job.id, { signal: this.abort.signal, onProgress: (j) => this.showProgress(j) });
      this.refreshList();
      if (end.state !== 'done') {
        this.progressText.textContent = end.state === 'cancelled' ? 'cancelled' : `${end.state}: ${end.error ?? ''}`;
        this.progressText.dataset.state = end.state;
        return;
      }
      await this.load(job.id);
    } finally {
      this.job = null;
      this.setBusy(false);
    }
  }

  showProgress(job) {
    this.progress.value = job.progress ?? 0;
    const eta = job.state === 'running' ? `, ETA ${formatEta(job.eta_s)}` : '';
    this.progressText.textContent = `${job.state} ${formatPercent(job.progress)}${job.stage ? ` (${job.stage})` : ''}${eta}`;
    this.progressText.dataset.state = job.state;
  }

  async cancel() {
    if (!this.job) return;
    try {
      await this.api.post(`jobs/${encodeURIComponent(this.job.id)}/cancel`, {});
    } catch (e) {
      this.progressText.textContent = describeError(e);
    }
  }

  // Shows a stored sweep; one still running is followed to its end.
  async load(id) {
    const job = await this.api.get(`sweeps/${encodeURIComponent(id)}`);
    if (!DONE_STATES.includes(job.state)) {
      // Followed in the background: a reload during a sweep does not wait for its end.
      this.onSweep?.(job);
      this.follow(job).catch((e) => { this.progressText.textContent = describeError(e); });
      return job;
    }
    if (job.state !== 'done') {
      this.progressText.textContent = `sweep ${id.slice(0, 8)} ${job.state}${job.error ? `: ${job.error}` : ''}`;
      this.progressText.dataset.state = job.state;
      return undefined;
    }
    const { rows } = await this.api.get(`sweeps/${encodeURIComponent(id)}/results`);
    this.sweep = job;
    this.rows = rows;
    this.selected = null;
    this.progress.value = 1;
    this.progressText.textContent = `sweep ${id.slice(0, 8)}: done`;
    this.progressText.dataset.state = 'done';
    this.draw();
    this.showInfo(job, rows);
    this.showDownloads(id);
    this.existing.value = id;
    if (!this.existing.value) this.refreshList();
    this.onSweep?.(job);
    return job;
  }

  showInfo(job, rows) {
    const ok = rows.filter((r) => r.status === 'ok').length;
    const exe = rows.filter((r) => r.executable === true).length;
    const landed = rows.filter((r) => r.sim_status === 'landed').length;
    const t = job.result?.timing;
    this.info.textContent = `sweep ${job.id.slice(0, 8)}: ${formatCount(rows.length)} targets, ${formatCount(ok)} planned, ` +
      `${formatCount(exe)} executable, ${formatCount(landed)} landed in simulation` +
      `${t?.targets_per_s ? ` · ${formatNumber(t.targets_per_s, 2)} targets/s` : ''}`;
    Object.assign(this.info.dataset, { targets: String(rows.length), planned: String(ok), executable: String(exe) });
  }

  showDownloads(id) {
    this.downloads.replaceChildren(
      el('span', { text: 'download: ' }),
      el('a', { href: this.api.url(`sweeps/${encodeURIComponent(id)}/results.csv`), download: `sweep-${id}.csv`, id: 'sweep-dl-csv', text: 'results (CSV)' }));
  }

  // The cells on the floor: one flat quad each, under its target.
  draw() {
    const cells = gridCells(this.rows, { groundZ: this.viewer.groundZ });
    this.cells = cells;
    const geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.BufferAttribute(quadPositions(cells), 3));
    geom.setAttribute('color', new THREE.BufferAttribute(new Float32Array(cells.length * 18), 3));
    geom.computeBoundingSphere();
    const mat = new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide, transparent: true, opacity: 0.85, depthWrite: false });
    this.mesh = new THREE.Mesh(geom, mat);
    this.mesh.name = 'sweep-cells';
    this.mesh.userData.cells = cells.length;
    this.outline = new THREE.LineLoop(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xdc2626 }));
    this.outline.name = 'sweep-selected';
    this.outline.visible = false;
    const group = new THREE.Group();
    group.name = 'sweep';
    group.add(this.mesh, this.outline);
    this.viewer.setOverlay('sweep', group);
    this.recolor();
    this.onDrawn?.(cells);
  }

  recolor() {
    if (!this.mesh) return;
    const column = this.colorSel.value;
    const { range, colors, flip, values } = sweepColors(this.rows, column);
    const attr = this.mesh.geometry.getAttribute('color');
    attr.array.set(quadColors(colors));
    attr.needsUpdate = true;
    this.mesh.userData.column = column;
    this.viewer.requestRender();
    const stops = [0, 0.25, 0.5, 0.75, 1].map((t) => cssColor(viridis(flip ? 1 - t : t)));
    const any = values.some((v) => v !== null);
    this.legend.replaceChildren(
      el('span', { text: any ? formatNumber(range.min, 3) : '–' }),
      el('span', { class: 'ramp', style: `background: linear-gradient(to right, ${stops.join(', ')})` }),
      el('span', { text: any ? formatNumber(range.max, 3) : '–' }),
      el('span', { class: 'no-plan', title: 'grey: no plan, or no value in this column' }, el('i'), ' none'));
    this.legend.dataset.column = column;
    this.legend.dataset.valued = String(values.filter((v) => v !== null).length);
  }

  // The cell under the pointer, or null.
  pick(e) {
    if (!this.mesh || !this.mesh.parent?.visible) return null;
    const r = this.viewer.renderer.domElement.getBoundingClientRect();
    const p = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(p, this.viewer.camera);
    this.mesh.updateMatrixWorld();
    const hit = this.raycaster.intersectObject(this.mesh, false)[0];
    return hit ? cellOfTriangle(hit.faceIndex) : null;
  }

  hover(e) {
    const i = this.pick(e);
    if (i === null) {
      this.tip.hidden = true;
      return;
    }
    const row = this.rows[i];
    this.tip.replaceChildren(el('table', { class: 'kv' }, ...cellSummary(row).map(([k, v]) => el('tr', {}, el('th', { text: k }), el('td', { text: v })))),
      el('div', { class: 'info', text: 'click: load its plan' }));
    const r = this.viewer.container.getBoundingClientRect();
    this.tip.style.left = `${Math.min(r.width - 260, e.clientX - r.left + 14)}px`;
    this.tip.style.top = `${Math.max(0, e.clientY - r.top + 14)}px`;
    this.tip.dataset.index = String(row.index);
    this.tip.hidden = false;
  }

  select(i) {
    const c = this.cells?.[i];
    if (!c || !this.outline) return;
    const [x, y, z] = c.center;
    const hx = c.size[0] / 2;
    const hy = c.size[1] / 2;
    this.outline.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array([
      x - hx, y - hy, z + 0.001, x + hx, y - hy, z + 0.001, x + hx, y + hy, z + 0.001, x - hx, y + hy, z + 0.001]), 3));
    this.outline.visible = true;
    this.selected = i;
    this.viewer.requestRender();
  }

  // Re-plans the cell as the sweep did (POST answers like POST api/plans; 503: every
  // planner is busy, so retry shortly) and hands the plan on.
  async clickCell(i) {
    const row = this.rows?.[i];
    if (!row || !this.sweep) return;
    this.select(i);
    this.cellStatus.textContent = `planning target ${row.index} (${formatNumber(row.x, 2)}, ${formatNumber(row.y, 2)})…`;
    this.cellStatus.dataset.state = 'busy';
    try {
      let plan;
      for (let tries = 0; ; ++tries) {
        try {
          plan = await this.api.post(`sweeps/${encodeURIComponent(this.sweep.id)}/cells/${row.index}/plan`, {});
          break;
        } catch (e) {
          if (e.status !== 503 || tries >= 4) throw e;
          await new Promise((r) => setTimeout(r, 1000));
        }
      }
      this.cellStatus.textContent = `target ${row.index}: plan ${String(plan.id).slice(0, 8)} (${plan.status})`;
      this.cellStatus.dataset.state = 'done';
      this.cellStatus.dataset.plan = plan.id;
      await this.onCellPlan?.(plan, row, this.simulateCell.checked && plan.status === 'ok');
    } catch (e) {
      this.cellStatus.textContent = `target ${row.index}: ${describeError(e)}`;
      this.cellStatus.dataset.state = 'error';
      this.say(this.cellStatus.textContent, 'error');
    }
  }

  clear() {
    this.sweep = null;
    this.rows = null;
    this.mesh = null;
    this.viewer.setOverlay('sweep', null);
    this.legend.replaceChildren();
    this.info.textContent = '';
    this.downloads.replaceChildren();
    this.tip.hidden = true;
  }
}

function gridText(params) {
  const g = (a) => (Array.isArray(a) && a.length === 3 ? `${a[0]}:${a[1]}:${a[2]}` : '');
  if (params?.targets) return `${params.targets.length} targets`;
  return params?.x ? `x ${g(params.x)} y ${g(params.y)}` : '';
}
