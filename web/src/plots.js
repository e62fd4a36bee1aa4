// The paper's Fig. 6: per joint, commanded versus measured position, velocity,
// acceleration and torque, limits drawn as dashed lines, torque events shaded.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { el } from './dom.js';
import { clipRange, eventBands, jointLimits, plotData, PLOTS, tickLabel } from './series.js';

const COLORS = { cmd: '#2563eb', meas: '#f97316', limit: '#dc2626' };

export class PlotsPanel {
  constructor(root, { onSeek } = {}) {
    this.root = root;
    this.onSeek = onSeek;  // a click on a plot: playback to that time
    this.select = el('select', { id: 'plot-joint', onchange: () => this.draw() });
    this.clip = el('input', { type: 'checkbox', id: 'plot-clip', checked: true, onchange: () => this.draw() });
    this.note = el('span', { class: 'info', id: 'plot-note' });
    this.grid = el('div', { class: 'plot-grid', id: 'plots' });
    // One legend for the four plots (they share their series).
    const key = (color, text, dash = false) => el('span', {}, el('i', { class: dash ? 'dash' : '', style: `border-color:${color}` }), text);
    const legend = el('div', { class: 'plot-legend', id: 'plot-legend' },
      key(COLORS.cmd, 'commanded (torque: demanded)'), key(COLORS.meas, 'measured (torque: applied)'),
      key(COLORS.limit, 'limit', true), el('span', {}, el('i', { class: 'band' }), 'torque event'),
      el('span', { class: 'info', text: 'click a plot: playback to that time' }));
    root.append(el('div', { class: 'row' }, el('label', {}, 'joint ', this.select),
      el('label', { title: 'spikes far past a limit would flatten the limit lines onto zero' }, this.clip, ' clip at 3× the limits'), this.note),
    legend, this.grid);
    this.charts = [];
    this.series = null;
    this.cursorT = null;
    new ResizeObserver(() => this.resize()).observe(this.grid);
  }

  // series: GET api/simulations/{id}/series; events: result.torque_events;
  // limitSources(name) -> objects with limits (feasibility row, joint).
  setData(series, events, limitSources) {
    this.series = series;
    this.events = events ?? [];
    this.limitSources = limitSources;
    const names = series.joints.map((j) => j.name);
    const withEvents = new Set(this.events.map((e) => e.joint));
    this.select.replaceChildren(...names.map((n) => el('option', { value: n, text: withEvents.has(n) ? `${n} (torque event)` : n })));
    // start on the joint with a torque event, else the one that moves most
    const moving = (j) => { const q = j.q_cmd ?? []; return Math.max(...q) - Math.min(...q); };
    const first = names.find((n) => withEvents.has(n)) ?? [...series.joints].sort((a, b) => moving(b) - moving(a))[0]?.name;
    if (first) this.select.value = first;
    this.note.textContent = `${this.events.length} torque event${this.events.length === 1 ? '' : 's'}`;
    this.draw();
  }

  draw() {
    for (const c of this.charts) c.destroy();
    this.charts = [];
    this.grid.replaceChildren();
    if (!this.series) return;
    const joint = this.series.joints.find((j) => j.name === this.select.value);
    if (!joint) return;
    const limits = jointLimits(joint, ...(this.limitSources?.(joint.name) ?? []));
    const bands = eventBands(this.events, joint.name);
    const width = this.plotWidth();
    for (const plot of PLOTS) {
      const box = el('div', { class: 'plot', dataset: { plot: plot.key } });
      this.grid.append(box);
      const [cmdLabel, measLabel] = plot.labels ?? ['commanded', 'measured'];
      const data = plotData(this.series.t, joint, plot, limits);
      const [lo, hi] = plot.limits(limits);
      const clip = this.clip.checked;
      const axis = { stroke: themeText(), grid: { stroke: 'rgba(127,127,127,0.2)' }, ticks: { stroke: 'rgba(127,127,127,0.4)' } };
      const opts = {
        title: `${joint.name} ${plot.title}`,
        width,
        height: 170,
        cursor: { sync: { key: 'throwmap-plots' }, drag: { x: false, y: false } },
        scales: { x: { time: false }, y: { range: (u, min, max) => clipRange(min, max, lo, hi, clip ? 3 : null) } },
        legend: { show: false },
        axes: [
          { ...axis, values: (u, splits) => splits.map((v) => tickLabel(v)) },
          // wide enough for its longest label ("-20k" was cut to "0,000")
          { ...axis, values: (u, splits) => splits.map((v) => tickLabel(v)),
            size: (u, values) => 18 + 7 * Math.max(3, ...(values ?? []).map((v) => String(v).length)) },
        ],
        series: [
          { label: 't [s]' },
          { label: cmdLabel, stroke: COLORS.cmd, width: 1.5 },
          { label: measLabel, stroke: COLORS.meas, width: 1.5 },
          { label: 'limit', stroke: COLORS.limit, dash: [6, 4], width: 1, points: { show: false } },
          { label: 'limit', stroke: COLORS.limit, dash: [6, 4], width: 1, points: { show: false } },
        ],
        hooks: {
          draw: [(u) => this.decorate(u, plot.key === 'torque' ? bands : [])],
          ready: [(u) => u.over.addEventListener('click', (e) => {
            const t = u.posToVal(e.offsetX, 'x');
            if (Number.isFinite(t)) this.onSeek?.(t);
          })],
        },
      };
      this.charts.push(new uPlot(opts, data, box));
    }
  }

  // Torque events as shaded bands, and the playback time as a vertical line.
  decorate(u, bands) {
    const { ctx } = u;
    const { top, height } = u.bbox;
    ctx.save();
    ctx.fillStyle = 'rgba(220, 38, 38, 0.15)';
    for (const [a, b] of bands) {
      const x0 = u.valToPos(a, 'x', true);
      const x1 = Math.max(u.valToPos(b, 'x', true), x0 + 2);
      ctx.fillRect(x0, top, x1 - x0, height);
    }
    if (this.cursorT !== null) {
      const x = u.valToPos(this.cursorT, 'x', true);
      ctx.strokeStyle = '#111827';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
    }
    ctx.restore();
  }

  clear() {
    this.series = null;
    this.events = [];
    this.select.replaceChildren();
    this.note.textContent = '';
    this.draw();
  }

  // The playback time, drawn on every plot (null: none).
  setTime(t) {
    this.cursorT = t;
    for (const c of this.charts) c.redraw(false, false);
  }

  plotWidth() {
    const w = this.grid.clientWidth || 800;
    return Math.max(260, Math.floor(w / 2) - 12);
  }

  resize() {
    const w = this.plotWidth();
    for (const c of this.charts) c.setSize({ width: w, height: 170 });
  }
}

// uPlot draws on a canvas, where CSS colours do not apply: read the theme's text colour.
function themeText() {
  return getComputedStyle(document.documentElement).getPropertyValue('--text').trim() || '#111827';
}
