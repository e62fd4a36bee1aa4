// Joint sliders with their limits, and the live self-collision check: every change asks
// the server for the link poses (POST api/robot/fk) and the contacts (POST
// api/robot/collision); only the newest slider position is ever in flight.
import { el } from './dom.js';
import { describeError } from './errors.js';
import { formatNumber, radToDeg } from './format.js';
import { latestOnly } from './latest.js';
import { collidingLinks, posesFromFk } from './poses.js';

export class JointPanel {
  // joints: GET api/robot/joints .joints; onPoses(Map) places the robot.
  constructor(root, { api, joints, onPoses, onCollision }) {
    this.api = api;
    this.joints = joints;
    this.onPoses = onPoses;
    this.onCollision = onCollision;
    this.q = Object.fromEntries(joints.map((j) => [j.name, 0]));
    this.sliders = new Map();
    this.mode = 'proxy';
    this.lastCollision = null;
    this.updates = 0;  // answered FK + collision queries
    this.poseUpdates = 0;  // answered FK queries (the first picture needs only these)

    this.status = el('div', { class: 'collision-status', id: 'collision-status', 'aria-live': 'polite', text: 'checking…' });
    this.pairs = el('ul', { class: 'pairs', id: 'collision-pairs' });
    this.error = el('div', { class: 'form-error', role: 'alert', id: 'joints-error' });
    const modeSel = el('select', { id: 'collision-mode', onchange: (e) => { this.mode = e.target.value; this.refresh(); } },
      el('option', { value: 'proxy', text: 'proxies (fast)' }), el('option', { value: 'mesh', text: 'shell meshes' }));
    const filter = el('input', { type: 'search', placeholder: 'filter joints', id: 'joint-filter',
      oninput: (e) => this.filter(e.target.value) });
    const reset = el('button', { type: 'button', id: 'joints-reset', text: 'zero pose', onclick: () => this.setAll({}) });
    this.list = el('div', { class: 'joint-list' });
    for (const j of joints) this.list.append(this.makeSlider(j));
    root.append(
      el('div', { class: 'row' }, el('label', {}, 'check ', modeSel), reset),
      this.status, this.pairs, this.error, filter, this.list);
    this.update = latestOnly(() => this.query());
  }

  makeSlider(j) {
    const lo = Number.isFinite(j.lower) ? j.lower : -Math.PI;
    const hi = Number.isFinite(j.upper) ? j.upper : Math.PI;
    const value = el('output', { class: 'joint-value', text: '0.0°' });
    const input = el('input', {
      type: 'range', min: lo, max: hi, step: 0.001, value: 0, id: `joint-${j.name}`, dataset: { joint: j.name },
      'aria-label': `${j.name} angle`,
    });
    input.addEventListener('input', () => {
      this.q[j.name] = Number(input.value);
      value.textContent = `${radToDeg(input.value).toFixed(1)}°`;
      this.update();
    });
    const limits = el('span', { class: 'joint-limits', text: `[${radToDeg(lo).toFixed(0)}°, ${radToDeg(hi).toFixed(0)}°]` });
    const row = el('div', { class: 'joint', dataset: { joint: j.name } },
      el('div', { class: 'joint-head' }, el('span', { class: 'joint-name', text: j.name }), value, limits), input);
    this.sliders.set(j.name, { input, value, row });
    return row;
  }

  filter(text) {
    const t = text.trim().toLowerCase();
    for (const [name, s] of this.sliders) s.row.hidden = t !== '' && !name.toLowerCase().includes(t);
  }

  // Sets joints (the others to 0) and queries once.
  setAll(values) {
    for (const j of this.joints) {
      const v = Number(values[j.name] ?? 0);
      this.q[j.name] = v;
      const s = this.sliders.get(j.name);
      s.input.value = String(v);
      s.value.textContent = `${radToDeg(v).toFixed(1)}°`;
    }
    this.refresh();
  }

  refresh() { this.update(); }

  // Non-zero joint values (for requests that take a configuration).
  configuration() {
    return Object.fromEntries(Object.entries(this.q).filter(([, v]) => v !== 0));
  }

  async query() {
    const q = { ...this.q };
    try {
      // The poses are placed as soon as they arrive; the collision check may take longer.
      const fk = this.api.post('robot/fk', { q }).then((res) => {
        this.onPoses(posesFromFk(res));
        ++this.poseUpdates;
      });
      const [, col] = await Promise.all([fk, this.api.post('robot/collision', { q, mode: this.mode })]);
      this.error.textContent = '';
      for (const s of this.sliders.values()) {
        s.input.classList.remove('invalid');
        s.input.removeAttribute('aria-invalid');
      }
      this.showCollision(col);
      ++this.updates;
    } catch (e) {
      this.error.textContent = describeError(e);
      const name = e.field?.startsWith('q.') ? e.field.slice(2) : null;
      this.sliders.get(name)?.input.classList.add('invalid');
      this.sliders.get(name)?.input.setAttribute('aria-invalid', 'true');
    }
  }

  showCollision(col) {
    this.lastCollision = col;
    const { links, pairs } = collidingLinks(col);
    this.status.textContent = col.free
      ? `collision-free (${col.mode}, ${col.pairs_checked} pairs checked)`
      : `${pairs.length} colliding pair${pairs.length === 1 ? '' : 's'} (${col.mode})`;
    this.status.dataset.state = col.free ? 'free' : 'collision';
    this.pairs.replaceChildren(...pairs.map(([a, b, d]) =>
      el('li', { text: `${a} ↔ ${b}  ${formatNumber(d * 1000, 1)} mm` })));
    this.onCollision?.(links, col);
  }
}
