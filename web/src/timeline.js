// Playback state of a sampled trajectory: the time, which frame it shows, play, pause,
// step, speed and scrub. No DOM and no clock: the caller feeds wall-clock deltas.

export class Timeline {
  // times: increasing sample times [s] (at least one).
  constructor(times) {
    if (!times || times.length === 0) throw new Error('a timeline needs at least one frame');
    this.times = Float64Array.from(times);
    for (let i = 1; i < this.times.length; ++i)
      if (!(this.times[i] >= this.times[i - 1])) throw new Error(`frame times must not decrease (frame ${i})`);
    this.t = this.times[0];
    this.speed = 1;
    this.playing = false;
    this.loop = false;
  }

  get start() { return this.times[0]; }
  get end() { return this.times[this.times.length - 1]; }
  get duration() { return this.end - this.start; }
  get frameCount() { return this.times.length; }

  // The last frame whose time is <= t (binary search).
  frameAt(t) {
    const ts = this.times;
    if (!(t > ts[0])) return 0;
    if (t >= ts[ts.length - 1]) return ts.length - 1;
    let lo = 0;
    let hi = ts.length - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (ts[mid] <= t) lo = mid;
      else hi = mid;
    }
    return lo;
  }

  get frame() { return this.frameAt(this.t); }

  seek(t) {
    const v = Number(t);
    this.t = Number.isFinite(v) ? Math.min(this.end, Math.max(this.start, v)) : this.start;
    return this.frame;
  }

  // Scrub position in [0, 1] of the duration.
  seekFraction(f) { return this.seek(this.start + Math.min(1, Math.max(0, f)) * this.duration); }
  get fraction() { return this.duration > 0 ? (this.t - this.start) / this.duration : 0; }

  play() {
    if (this.t >= this.end && !this.loop) this.t = this.start;  // replay from the start
    this.playing = true;
  }
  pause() { this.playing = false; }
  toggle() { if (this.playing) this.pause(); else this.play(); }

  setSpeed(s) {
    const v = Number(s);
    if (!(v > 0) || !Number.isFinite(v)) throw new Error(`speed must be a positive number, not ${s}`);
    this.speed = v;
  }

  // Moves n frames (negative: back) and pauses.
  step(n = 1) {
    this.playing = false;
    const i = Math.min(this.frameCount - 1, Math.max(0, this.frame + Math.trunc(n)));
    this.t = this.times[i];
    return i;
  }

  // Advances by a wall-clock delta [s] while playing; stops at the end (or wraps when
  // looping). Returns true when the shown frame changed.
  tick(dtWall) {
    if (!this.playing || !(dtWall > 0)) return false;
    const before = this.frame;
    let t = this.t + dtWall * this.speed;
    if (t >= this.end) {
      if (this.loop && this.duration > 0) t = this.start + ((t - this.start) % this.duration);
      else {
        t = this.end;
        this.playing = false;
      }
    }
    this.t = t;
    return this.frame !== before || !this.playing;
  }
}

// "1.23 / 4.56 s"
export function formatTime(t, end) {
  return `${t.toFixed(2)} / ${end.toFixed(2)} s`;
}
