// Simulation of a plan: submit (a job when it takes longer than wait_ms), the ball's arc
// and landing point with the error to the target, the robot's measured motion for
// playback, and the series for the plots.
import * as THREE from 'three';
import { waitForJob } from './api.js';
import { el, SpecForm } from './dom.js';
import { describeError } from './errors.js';
import { TARGET_RADIUS_M } from './feasibility.js';
import { formatEta, formatNumber, formatPercent } from './format.js';
import { SIM_FIELDS } from './plan_fields.js';
import { posesFromFrame } from './poses.js';
import { nextEvery } from './series.js';
import { dashed, marker, tube } from './scene_paths.js';

export class SimPanel {
  constructor(root, { api, viewer, getPlan, onResult, onClear, say }) {
    this.api = api;
    this.viewer = viewer;
    this.getPlan = getPlan;
    this.onResult = onResult;
    this.onClear = onClear;
    this.say = say ?? (() => {});
    this.sim = null;
    this.poses = null;
    this.series = null;
    this.job = null;

    this.form = new SpecForm(SIM_FIELDS, { id: 'sim-form' });
    this.runBtn = el('button', { type: 'button', id: 'sim-run', class: 'primary', text: 'Simulate plan', onclick: () => this.run() });
    this.cancelBtn = el('button', { type: 'button', id: 'sim-cancel', text: 'Cancel', disabled: true, onclick: () => this.cancel() });
    this.progress = el('progress', { id: 'sim-progress', max: 1, value: 0 });
    this.status = el('div', { class: 'info', id: 'sim-status', 'aria-live': 'polite' });
    this.summary = el('div', { class: 'summary', id: 'sim-summary' });
    this.events = el('div', { class: 'report', id: 'sim-events' });
    this.downloads = el('div', { class: 'downloads', id: 'sim-downloads' });
    root.append(this.form.element, el('div', { class: 'row' }, this.runBtn, this.cancelBtn, this.progress),
      this.status, this.summary, this.events, this.downloads);
  }

  async run() {
    const plan = this.getPlan();
    if (!plan || plan.status !== 'ok') {
      this.status.textContent = 'plan a throw first (a plan with status ok)';
      this.status.dataset.state = 'error';
      return;
    }
    let options;
    try {
      options = this.form.value();
    } catch (e) {
      this.fail(e);
      return;
    }
    this.runBtn.disabled = true;
    this.cancelBtn.disabled = false;
    this.progress.value = 0;
    this.status.textContent = 'simulating…';
    this.status.dataset.state = 'busy';
    try {
      let sim = await this.api.post('simulations', { plan: plan.id, options, wait_ms: 1500 });
      if (!sim.result || !['done', undefined].includes(sim.state)) {
        this.job = sim;
        const end = await waitForJob(this.api, sim.id, {
          onProgress: (j) => {
            this.progress.value = j.progress ?? 0;
            this.status.textContent = `simulating… ${formatPercent(j.progress)}, ETA ${formatEta(j.eta_s)}`;
          },
        });
        if (end.state !== 'done') throw new Error(end.state === 'cancelled' ? 'cancelled' : `simulation failed: ${end.error ?? ''}`);
        sim = await this.api.get(`simulations/${sim.id}`);
      }
      this.progress.value = 1;
      await this.show(sim);
    } catch (e) {
      this.form.showError(e, ['plan']);
      this.fail(e);
    } finally {
      this.job = null;
      this.runBtn.disabled = false;
      this.cancelBtn.disabled = true;
    }
  }

  fail(e) {
    this.clear();
    this.status.textContent = `not simulated: ${describeError(e)}`;
    this.status.dataset.state = 'error';
    this.say(this.status.textContent, 'error');
  }

  // Nothing of an older simulation stays drawn or listed.
  clear() {
    this.sim = null;
    this.poses = null;
    this.series = null;
    this.viewer.setOverlay('simulation', null);
    this.status.textContent = '';
    delete this.status.dataset.state;
    this.progress.value = 0;
    this.summary.replaceChildren();
    this.events.replaceChildren();
    this.downloads.replaceChildren();
    this.onClear?.();
  }

  async cancel() {
    if (!this.job) return;
    try {
      await this.api.post(`jobs/${this.job.id}/cancel`, {});
    } catch (e) {
      this.status.textContent = describeError(e);
    }
  }

  async show(sim) {
    this.sim = sim;
    const r = sim.result ?? {};
    const [poses, series] = await Promise.all([
      this.decimated(`simulations/${sim.id}/poses`, 10),
      this.decimated(`simulations/${sim.id}/series`, 5),
    ]);
    this.poses = poses;
    this.series = series;
    this.draw(r, poses);
    this.showSummary(sim);
    this.showEvents(r);
    this.showDownloads(sim);
    const landed = r.status === 'landed' && r.landing?.landed !== false;
    const err = r.landing?.error;
    const hit = landed && Number(err) <= TARGET_RADIUS_M;
    this.status.textContent = landed
      ? `simulation ${String(sim.id).slice(0, 8)}: landed ${formatNumber(err, 3)} m from the target (${hit ? 'a hit' : `a miss: the target's radius is ${TARGET_RADIUS_M} m`})`
      : `simulation ${String(sim.id).slice(0, 8)} failed: ${failureText(r, sim)}`;
    this.status.dataset.state = landed ? 'done' : 'failed';
    this.status.dataset.hit = String(hit);
    this.say(this.status.textContent, hit ? 'good' : 'error');
    this.onResult?.(sim, poses, series);
  }

  // GET with ?every=N, raising N when the server says the answer would be too long.
  async decimated(path, every) {
    for (let tries = 0; ; ++tries) {
      try {
        return await this.api.get(path, { every });
      } catch (e) {
        const next = nextEvery(e, every);
        if (next === null || tries >= 3) throw e;
        every = next;
      }
    }
  }

  draw(r, poses) {
    const g = new THREE.Group();
    g.name = 'simulation';
    const path = (r.ball_path ?? []).map((row) => (row.length === 4 ? row.slice(1) : row));
    const arc = path.length ? path : (poses?.frames ?? []).map((f) => f.ball).filter(Boolean);
    if (arc.length > 1) g.add(tube(arc, '#7c3aed', 0.005));
    const landing = r.landing ?? {};
    if (landing.p && landing.landed !== false && r.status === 'landed') {
      g.add(marker(landing.p, '#7c3aed', 0.03));
      if (landing.target) g.add(dashed(landing.p, landing.target, 0x111827));
    }
    this.ball = marker(arc[0] ?? [0, 0, 0], '#facc15', 0.0285);
    this.ball.name = 'ball';
    g.add(this.ball);
    this.viewer.setOverlay('simulation', g);
    if (landing.target) this.viewer.setTarget(landing.target);
  }

  showSummary(sim) {
    const r = sim.result ?? {};
    const land = r.landing ?? {};
    const rel = r.release ?? {};
    const err = land.error;
    const rows = [
      ['status', r.status ?? sim.state],
      ['landed', land.landed ? `yes, at t = ${formatNumber(land.t, 3)} s` : 'no'],
      ['landing point', land.p && land.landed ? land.p.map((v) => formatNumber(v, 3)).join(', ') : '–'],
      ['target', land.target ? land.target.map((v) => formatNumber(v, 3)).join(', ') : '–'],
      ['landing error', err === null || err === undefined ? '–' : `${formatNumber(err, 3)} m`],
      ['release speed', rel.speed === undefined ? '–' : `${formatNumber(rel.speed, 3)} m/s (planned ${formatNumber(Math.hypot(...(rel.planned_v ?? [NaN])), 3)})`],
      ['release position error', rel.p_error_norm === undefined ? '–' : `${formatNumber(rel.p_error_norm * 1000, 1)} mm`],
    ];
    this.summary.replaceChildren(el('table', { class: 'kv' }, ...rows.map(([k, v]) => el('tr', {}, el('th', { text: k }), el('td', { text: String(v) })))));
    const e = el('div', { class: 'landing-error', id: 'landing-error' });
    const landed = r.status === 'landed' && land.landed !== false && err !== null && err !== undefined;
    e.textContent = landed ? `landing error to the target: ${formatNumber(err, 3)} m` : `the simulation failed: ${failureText(r, sim)}`;
    e.dataset.error = landed ? String(err) : '';
    e.dataset.state = landed ? 'landed' : 'failed';
    this.summary.prepend(e);
  }

  showEvents(r) {
    const ev = r.torque_events ?? [];
    const vel = r.velocity_events ?? [];
    const velNote = el('div', { class: vel.length ? 'violations' : 'no-violations',
      text: vel.length ? `${vel.length} velocity event${vel.length === 1 ? '' : 's'}: ${[...new Set(vel.map((v) => v.joint))].join(', ')}` : 'no velocity events' });
    if (!ev.length) {
      this.events.replaceChildren(el('div', { class: 'no-violations', text: 'no torque events (no joint asked for more than its limit)' }), velNote);
      return;
    }
    this.events.replaceChildren(el('div', { class: 'violations', text: `${ev.length} torque event${ev.length === 1 ? '' : 's'}` }), velNote,
      el('table', { class: 'feasibility', id: 'torque-events' },
        el('thead', {}, el('tr', {}, ...['joint', 't start [s]', 't end [s]', 'peak demand [N·m]', 'limit [N·m]'].map((h) => el('th', { text: h })))),
        el('tbody', {}, ...ev.map((x) => el('tr', { class: 'violation' }, ...[x.joint, formatNumber(x.t_start, 3), formatNumber(x.t_end, 3),
          formatNumber(x.peak_demand, 2), formatNumber(x.limit, 2)].map((c) => el('td', { text: String(c) })))))));
  }

  showDownloads(sim) {
    this.downloads.replaceChildren(
      el('span', { text: 'download: ' }),
      el('a', { href: this.api.url(`simulations/${sim.id}/result.json`), download: `simulation-${sim.id}.json`, id: 'sim-dl-json', text: 'results (JSON)' }),
      ' · ',
      el('a', { href: this.api.url(`simulations/${sim.id}/series.csv`), download: `simulation-${sim.id}.csv`, id: 'sim-dl-csv', text: 'series (CSV)' }));
  }

  framePoses(i) {
    const f = this.poses.frames[i];
    const ball = f.ball;
    if (ball && this.ball) this.ball.position.set(ball[0], ball[1], ball[2]);
    return posesFromFrame(this.poses.links, f.poses);
  }
}

// Why a simulation did not give a landing, in words.
const FAILURES = {
  diverged: 'it diverged (a joint went faster than 500 rad/s: the servo is unstable at this step dt)',
  non_finite_state: 'the state became NaN or infinite',
  time_cap: 'the ball did not land before the time cap',
};

export function failureText(r, sim) {
  if (!r || !r.status) return sim?.error ?? sim?.state ?? 'no result';
  const base = FAILURES[r.status] ?? String(r.status).replace(/_/g, ' ');
  return r.message ? `${base}: ${r.message}` : base;
}
