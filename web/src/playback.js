// The timeline bar: play, pause, step, speed and scrub over the frames of a plan or a
// simulation; each shown frame goes to onFrame(index). Timing maths is in timeline.js.
import { el } from './dom.js';
import { formatTime, Timeline } from './timeline.js';

export class PlaybackBar {
  constructor(root, { viewer }) {
    this.viewer = viewer;
    this.timeline = null;
    this.source = null;  // {name, times, phases, onFrame}
    this.lastNow = null;
    this.shown = -1;

    this.playBtn = el('button', { type: 'button', id: 'play', text: '▶ play', disabled: true, onclick: () => this.toggle() });
    this.backBtn = el('button', { type: 'button', id: 'step-back', text: '◀ step', title: 'one frame back', disabled: true, onclick: () => this.step(-1) });
    this.fwdBtn = el('button', { type: 'button', id: 'step-fwd', text: 'step ▶', title: 'one frame on', disabled: true, onclick: () => this.step(1) });
    this.speed = el('select', { id: 'speed', onchange: () => this.timeline?.setSpeed(this.speed.value) },
      ...[0.05, 0.1, 0.25, 0.5, 1, 2].map((s) => el('option', { value: s, text: `${s}×` })));
    this.speed.value = '0.25';
    this.loop = el('input', { type: 'checkbox', id: 'loop', onchange: () => { if (this.timeline) this.timeline.loop = this.loop.checked; } });
    this.scrub = el('input', { type: 'range', id: 'scrub', min: 0, max: 1000, step: 1, value: 0, disabled: true,
      oninput: () => this.seekFraction(Number(this.scrub.value) / 1000) });
    this.time = el('span', { class: 'time', id: 'time', text: 'no trajectory' });
    this.phase = el('span', { class: 'phase', id: 'phase' });
    this.sourceSel = el('select', { id: 'playback-source', onchange: () => this.select(this.sourceSel.value) });
    this.sources = new Map();
    root.append(this.sourceSel, this.backBtn, this.playBtn, this.fwdBtn, el('label', {}, 'speed ', this.speed),
      el('label', {}, this.loop, ' loop'), this.scrub, this.time, this.phase);
    this.stopAnimator = viewer.addAnimator((now) => this.animate(now));
  }

  // name: 'plan' | 'simulation'; times [s]; phases (optional); onFrame(i).
  addSource(name, label, times, phases, onFrame) {
    this.sources.set(name, { name, label, times, phases, onFrame });
    this.sourceSel.replaceChildren(...[...this.sources.values()].map((s) => el('option', { value: s.name, text: s.label })));
    this.sourceSel.value = name;
    this.select(name);
  }

  // A source that no longer exists (a failed plan, a cleared simulation).
  removeSource(name) {
    if (!this.sources.delete(name)) return;
    this.sourceSel.replaceChildren(...[...this.sources.values()].map((s) => el('option', { value: s.name, text: s.label })));
    if (this.source?.name !== name) return;
    const next = [...this.sources.keys()].pop();
    if (next) {
      this.sourceSel.value = next;
      this.select(next);
      return;
    }
    this.source = null;
    this.timeline = null;
    for (const b of [this.playBtn, this.backBtn, this.fwdBtn, this.scrub]) b.disabled = true;
    this.playBtn.textContent = '▶ play';
    this.time.textContent = 'no trajectory';
    this.phase.textContent = '';
    this.onTime?.(null);
  }

  select(name) {
    const s = this.sources.get(name);
    if (!s || this.source === s) return;
    this.sourceSel.value = name;
    this.source = s;
    this.timeline = new Timeline(s.times);
    this.timeline.setSpeed(this.speed.value);
    this.timeline.loop = this.loop.checked;
    for (const b of [this.playBtn, this.backBtn, this.fwdBtn, this.scrub]) b.disabled = false;
    this.shown = -1;
    this.show();
  }

  toggle() {
    if (!this.timeline) return;
    this.timeline.toggle();
    this.lastNow = null;
    this.show();
    this.viewer.requestRender();
  }

  step(n) {
    if (!this.timeline) return;
    this.timeline.step(n);
    this.show();
  }

  seekFraction(f) {
    if (!this.timeline) return;
    this.timeline.pause();
    this.timeline.seekFraction(f);
    this.show(false);
  }

  seek(t) {
    if (!this.timeline) return;
    this.timeline.seek(t);
    this.show();
  }

  animate(now) {
    const tl = this.timeline;
    if (!tl || !tl.playing) {
      this.lastNow = null;
      return false;
    }
    if (this.lastNow !== null) tl.tick((now - this.lastNow) / 1000);
    this.lastNow = now;
    this.show();
    return tl.playing;
  }

  show(moveScrub = true) {
    const tl = this.timeline;
    if (!tl) return;
    const i = tl.frame;
    if (i !== this.shown) {
      this.shown = i;
      this.source.onFrame(i);
      this.viewer.requestRender();
    }
    this.playBtn.textContent = tl.playing ? '❚❚ pause' : '▶ play';
    this.time.textContent = `${formatTime(tl.t, tl.end)}  frame ${i + 1}/${tl.frameCount}`;
    const ph = this.source.phases?.[i];
    this.phase.textContent = ph ?? '';
    this.phase.dataset.phase = ph ?? '';
    if (moveScrub) this.scrub.value = String(Math.round(tl.fraction * 1000));
    this.onTime?.(tl.t);
  }
}
