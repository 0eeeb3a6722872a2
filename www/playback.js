// Playback clock: play/pause, speed, scrub, frame step and loop, with keyboard shortcuts.

/** A clock in seconds of motion time, driven by requestAnimationFrame timestamps. */
export class Playback {
  constructor() {
    this.time = 0;
    this.speed = 1;
    this.playing = true;
    this.loop = true;
    this.duration = 1;
    this.frameTime = 1 / 30;
    this.last = null;
    this.ui = null;
  }

  /** Sets the length of the longest shown clip (scrub range) and the frame step. */
  setDuration(duration, frameTime) {
    this.duration = Math.max(duration, 1e-3);
    this.frameTime = frameTime;
  }

  /** Advances the clock to timestamp `now` (ms) and returns the motion time. */
  tick(now) {
    if (this.last !== null && this.playing) {
      this.time += ((now - this.last) / 1000) * this.speed;
      if (this.time >= this.duration) this.time = this.loop ? this.time % this.duration : this.duration;
    }
    this.last = now;
    this.refresh();
    return this.time;
  }

  toggle() {
    this.playing = !this.playing;
    this.refresh();
  }

  step(frames) {
    this.playing = false;
    const d = this.duration;
    this.time = (((this.time + frames * this.frameTime) % d) + d) % d;
    this.refresh();
  }

  setSpeed(speed) {
    this.speed = Math.min(4, Math.max(0.05, speed));
    this.refresh();
  }

  /** Wires buttons and sliders (any may be missing) and the keyboard shortcuts. */
  bind(ui) {
    this.ui = ui;
    ui.play?.addEventListener('click', () => this.toggle());
    ui.stepBack?.addEventListener('click', () => this.step(-1));
    ui.stepForward?.addEventListener('click', () => this.step(1));
    ui.speed?.addEventListener('input', () => this.setSpeed(Number(ui.speed.value)));
    ui.scrub?.addEventListener('input', () => {
      this.playing = false;
      this.time = Number(ui.scrub.value) * this.duration;
      this.refresh();
    });
    ui.loop?.addEventListener('change', () => { this.loop = ui.loop.checked; });
    window.addEventListener('keydown', (e) => {
      if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
      if (e.target instanceof HTMLTextAreaElement) return;
      if (e.key === ' ') { this.toggle(); e.preventDefault(); }
      else if (e.key === 'ArrowLeft') { this.step(-1); e.preventDefault(); }
      else if (e.key === 'ArrowRight') { this.step(1); e.preventDefault(); }
      else if (e.key === '+' || e.key === '=') this.setSpeed(this.speed * 1.25);
      else if (e.key === '-') this.setSpeed(this.speed / 1.25);
      else if (e.key === 'l' || e.key === 'L') {
        this.loop = !this.loop;
        if (ui.loop) ui.loop.checked = this.loop;
      }
    });
  }

  refresh() {
    const ui = this.ui;
    if (!ui) return;
    if (ui.play) ui.play.textContent = this.playing ? 'Pause' : 'Play';
    if (ui.speed && document.activeElement !== ui.speed) ui.speed.value = String(this.speed);
    if (ui.speedValue) ui.speedValue.textContent = `${this.speed.toFixed(2)}×`;
    if (ui.scrub && document.activeElement !== ui.scrub) ui.scrub.value = String(this.time / this.duration);
  }
}
