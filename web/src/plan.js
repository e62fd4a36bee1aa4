// Throw planning: the request form (the paper's experiment as a preset), the plan's
// phases drawn over the SRM, the velocity line, and the feasibility report.
import * as THREE from 'three';
import { el, SpecForm } from './dom.js';
import { describeError } from './errors.js';
import { formatRatio, limitTable, PHASE_COLORS, planVerdict, QUANTITIES } from './feasibility.js';
import { formatNumber } from './format.js';
import { posesFromFrame } from './poses.js';
import { PLAN_FIELDS } from './plan_fields.js';
import { arrow, marker, phasePath, tube } from './scene_paths.js';

export class PlanPanel {
  constructor(root, { api, viewer, getConfiguration, onPlan, onClear, onSeek, say }) {
    this.api = api;
    this.viewer = viewer;
    this.getConfiguration = getConfiguration;
    this.onPlan = onPlan;
    this.onClear = onClear;  // a failed request: the old plan must not stay drawn
    this.onSeek = onSeek;  // a report row clicked: playback to that time
    this.say = say ?? (() => {});
    this.presets = {};
    this.plan = null;
    this.poses = null;

    this.form = new SpecForm(PLAN_FIELDS, { id: 'plan-form' });
    this.presetSel = el('select', { id: 'plan-preset' }, el('option', { value: '', text: '(no preset)' }));
    this.presetBtn = el('button', { type: 'button', id: 'plan-load-preset', text: 'Load preset', onclick: () => this.loadPreset() });
    this.usePose = el('input', { type: 'checkbox', id: 'plan-use-pose' });
    this.srmSel = el('select', { id: 'plan-srm', name: 'srm' });
    this.srmError = el('div', { class: 'field-error', role: 'alert', id: 'plan-srm-error', dataset: { for: 'srm' } });
    this.srmSel.setAttribute('aria-describedby', 'plan-srm-error');
    // The map a plan was placed in is drawn only when asked: a 100k-point cloud over the
    // path hides the path.
    this.showMap = el('input', { type: 'checkbox', id: 'plan-show-map' });
    this.planBtn = el('button', { type: 'button', id: 'plan-run', class: 'primary', text: 'Plan throw', onclick: () => this.run() });
    this.status = el('div', { class: 'info', id: 'plan-status', 'aria-live': 'polite' });
    this.summary = el('div', { class: 'summary', id: 'plan-summary' });
    this.report = el('div', { class: 'report', id: 'plan-report' });
    this.downloads = el('div', { class: 'downloads', id: 'plan-downloads' });
    const legend = el('div', { class: 'phase-legend' }, ...Object.entries(PHASE_COLORS).map(([p, c]) =>
      el('span', {}, el('i', { style: `background:${c}` }), p === 'velocity' ? 'velocity line' : `${p} phase`)));

    root.append(
      el('div', { class: 'row' }, this.presetSel, this.presetBtn),
      el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'SRM to plan in' }), this.srmSel), this.srmError,
      this.form.element,
      el('label', {}, this.usePose, ' start from the slider pose (q_initial)'),
      el('label', {}, this.showMap, " draw the plan's map under it"),
      el('div', { class: 'row' }, this.planBtn), this.status, legend, this.summary, this.report, this.downloads);
    this.loadPresets();
  }

  async loadPresets() {
    try {
      this.presets = (await this.api.get('presets/plan')) ?? {};
      const names = Object.keys(this.presets);
      this.presetSel.replaceChildren(...names.map((n) => el('option', { value: n, text: n === 'paper' ? "the paper's experiment" : n })),
        el('option', { value: '', text: '(no preset)' }));
      if (names.includes('paper')) {
        this.presetSel.value = 'paper';
        this.loadPreset();
      }
    } catch (e) {
      this.status.textContent = `presets: ${describeError(e)}`;
    }
  }

  loadPreset() {
    const p = this.presets[this.presetSel.value];
    if (!p) return;
    this.form.fill(p);
    if (p.target) this.viewer.setTarget(p.target);
  }

  // The built maps to choose from; none chosen: the server's default right-arm map.
  setMaps(maps) {
    const current = this.srmSel.value;
    const done = maps.filter((m) => m.state === 'done');
    this.srmSel.replaceChildren(el('option', { value: '', text: "(server default: the right arm's map)" }),
      ...done.map((m) => el('option', { value: m.id, text: `${m.id.slice(0, 8)} ${m.params?.chain_tip ?? ''} ${m.params?.samples ?? ''}` })));
    if (current) this.srmSel.value = current;
  }

  body() {
    const request = this.form.value();
    if (this.usePose.checked) request.q_initial = this.getConfiguration();
    const body = { request };
    if (this.presetSel.value) body.preset = this.presetSel.value;
    if (this.srmSel.value) body.srm = this.srmSel.value;
    return body;
  }

  async run() {
    let body;
    this.srmError.textContent = '';
    this.srmSel.classList.remove('invalid');
    this.srmSel.removeAttribute('aria-invalid');
    try {
      body = this.body();
    } catch (e) {
      this.fail(e);
      return;
    }
    this.planBtn.disabled = true;
    this.status.textContent = 'planning…';
    this.status.dataset.state = 'busy';
    const t0 = performance.now();
    try {
      const plan = await this.post(body);
      await this.show(plan, (performance.now() - t0) / 1000);
    } catch (e) {
      const name = this.form.showError(e, ['srm', 'preset', 'q_initial']);
      if (name === 'srm') {
        this.srmError.textContent = e.detail;
        this.srmSel.classList.add('invalid');
        this.srmSel.setAttribute('aria-invalid', 'true');
      }
      this.fail(e);
    } finally {
      this.planBtn.disabled = false;
    }
  }

  // A refused or failed request: the message in the status line, nothing stale drawn.
  fail(e) {
    this.clear();
    this.status.textContent = `not planned: ${describeError(e)}`;
    this.status.dataset.state = 'error';
    this.say(this.status.textContent, 'error');
  }

  clear() {
    this.plan = null;
    this.poses = null;
    this.viewer.setOverlay('plan', null);
    this.summary.replaceChildren();
    this.report.replaceChildren();
    this.downloads.replaceChildren();
    this.onClear?.();
  }

  // POST api/plans is synchronous; 503 means every planner slot is busy: retry shortly.
  async post(body) {
    for (let tries = 0; ; ++tries) {
      try {
        return await this.api.post('plans', body);
      } catch (e) {
        if (e.status !== 503 || tries >= 4) throw e;
        this.status.textContent = 'the planners are busy; retrying…';
        await new Promise((r) => setTimeout(r, 1000));
      }
    }
  }

  // Shows a plan (a fresh answer or a stored one); seconds: how long planning took.
  async show(plan, seconds = null) {
    this.plan = plan;
    this.viewer.setTarget(plan.request?.target ?? null);
    if (plan.request) this.form.fill(plan.request);
    this.showSummary(plan);
    this.showReport(plan);
    this.showDownloads(plan);
    const verdict = planVerdict(plan);
    const took = seconds === null ? '' : ` (${seconds.toFixed(1)} s)`;
    this.status.textContent = `plan ${String(plan.id ?? '').slice(0, 8)}: ${verdict.text}${took}`;
    this.status.dataset.state = plan.status;
    this.status.dataset.verdict = verdict.state;
    this.say(this.status.textContent, verdict.state === 'executable' ? 'good' : 'error');
    if (plan.status !== 'ok' || !plan.trajectory?.length) {
      this.poses = null;
      this.viewer.setOverlay('plan', null);
      this.onPlan?.(plan, null);
      return;
    }
    this.poses = await this.api.get(`plans/${plan.id}/poses`, { every: 1 });
    this.draw(plan, this.poses);
    this.onPlan?.(plan, this.poses);
  }

  draw(plan, poses) {
    const g = new THREE.Group();
    const phases = poses.frames.map((f) => f.phase);
    const ee = poses.ee ?? poses.frames.map((f) => f.poses[poses.links.indexOf(plan.grasp_link)].slice(0, 3));
    g.add(phasePath(ee, phases));
    if (plan.line?.length) {
      const line = tube(plan.line.map((l) => l.p_W), '#f59e0b', 0.003);
      line.name = 'planned-line';
      g.add(line);
    }
    const rel = plan.release_point_actual ?? plan.line?.[plan.line.length - 1]?.p_W;
    if (rel && plan.release?.V_W) {
      g.add(marker(rel, '#111827', 0.012));
      g.add(arrow(rel, plan.release.V_W, 0.25, 0x111827));
    }
    if (plan.landing_point) g.add(marker(plan.landing_point, '#a855f7', 0.02));
    g.name = 'plan';
    this.viewer.setOverlay('plan', g);
  }

  showSummary(plan) {
    const r = plan.release ?? {};
    const rows = [
      ['status', plan.status],
      ['release speed', `${formatNumber(r.speed, 3)} m/s`],
      ['pitch / yaw', `${formatNumber(r.pitch_deg, 1)}° / ${formatNumber(r.yaw_deg, 1)}°`],
      ['flight time', `${formatNumber(r.flight_time, 3)} s`],
      ['planned landing miss', plan.landing_miss_m === undefined ? '–' : `${formatNumber(plan.landing_miss_m * 1000, 1)} mm`],
      ['candidates tried', plan.candidates_tried ?? '–'],
      ['feasible', plan.feasible === undefined ? '–' : plan.feasible ? 'yes' : 'no (see the marked limits)'],
    ];
    if (typeof plan.method === 'string') rows.push(['method', plan.method]);
    if (typeof plan.executable === 'boolean') rows.push(['executable', plan.executable ? 'yes' : 'no']);
    if (plan.status !== 'ok' && plan.rejected && typeof plan.rejected === 'object') {
      const why = Object.entries(plan.rejected).filter(([, n]) => Number(n) > 0).map(([k, n]) => `${String(k).replace(/_/g, ' ')}: ${n}`);
      rows.push(['candidates rejected', why.length ? why.join(', ') : 'none']);
    }
    this.summary.replaceChildren(el('table', { class: 'kv' }, ...rows.map(([k, v]) => el('tr', {}, el('th', { text: k }), el('td', { text: String(v) })))));
  }

  // Worst ratio to a limit first; the cell holds the peak, the limit, the ratio and the
  // peak's time; a row click seeks playback to the worst peak.
  showReport(plan) {
    const { rows, violations } = limitTable(plan.feasibility);
    if (!rows.length) {
      this.report.replaceChildren();
      return;
    }
    const head = el('tr', {}, el('th', { text: 'joint' }), el('th', { text: '× limit', title: 'the worst peak over its limit' }),
      ...QUANTITIES.map((q) => el('th', { text: `${q.label} peak / limit [${q.unit}]` })));
    const body = rows.map((r) => {
      const tr = el('tr', { class: r.ok ? 'ok' : 'violation', dataset: { joint: r.joint, ratio: r.worst ? String(r.worst.ratio) : '' },
        tabindex: r.worst?.time !== null && r.worst?.time !== undefined ? 0 : undefined,
        title: r.worst?.time !== null && r.worst?.time !== undefined ? `click: playback to t = ${formatNumber(r.worst.time, 2)} s` : undefined },
      el('td', { text: r.joint }),
      el('td', { class: r.worst && r.worst.ratio > 1 ? 'ratio violation' : 'ratio', text: r.worst ? formatRatio(r.worst.ratio) : '–' }),
      ...r.cells.map((c) => el('td', { class: c.ok ? 'ok' : 'violation' },
        `${formatNumber(c.peak, 2)} / ${c.limit === null ? '?' : formatNumber(c.limit, 2)}${c.ok ? '' : ' ✗'}`,
        c.time !== null ? el('span', { class: 'peak-time', text: ` @${formatNumber(c.time, 2)} s` }) : null)));
      const seek = () => { if (r.worst?.time !== null && r.worst?.time !== undefined) this.onSeek?.(r.worst.time); };
      tr.addEventListener('click', seek);
      tr.addEventListener('keydown', (e) => { if (e.key === 'Enter') seek(); });
      return tr;
    });
    this.report.replaceChildren(
      el('div', { class: violations ? 'violations' : 'no-violations', id: 'plan-violations',
        text: violations ? `${violations} limit${violations === 1 ? '' : 's'} exceeded (✗)` : 'every known limit holds' }),
      el('table', { class: 'feasibility', id: 'feasibility-table' }, el('thead', {}, head), el('tbody', {}, ...body)));
  }

  showDownloads(plan) {
    this.downloads.replaceChildren(
      el('span', { text: 'download: ' }),
      el('a', { href: this.api.url(`plans/${plan.id}`), download: `plan-${plan.id}.json`, id: 'plan-dl-json', text: 'plan (JSON)' }),
      ' · ',
      el('a', { href: this.api.url(`plans/${plan.id}/trajectory.csv`), download: `plan-${plan.id}.csv`, id: 'plan-dl-csv', text: 'trajectory (CSV)' }));
  }

  // Robot poses of one frame of the plan.
  framePoses(i) {
    return posesFromFrame(this.poses.links, this.poses.frames[i].poses);
  }
}
