// Playback clock: play/pause, speed, scrub, frame step and loop, with keyboard shortcuts.

/** The speed range of the page's slider (and of the +/− keys). */
export const SPEED_MIN = 0.1;
export const SPEED_MAX = 3;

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
      if (this.time >= this.duration) {
        if (this.loop) this.time %= this.duration;
        else {
          // Played once through: stopped at the end, and the button says so.
          this.time = this.duration;
          this.playing = false;
        }
      }
    }
    this.last = now;
    this.refresh();
    return this.time;
  }

  /** Plays or pauses; playing from the end (loop off) starts again from the beginning. */
  toggle() {
    this.playing = !this.playing;
    if (this.playing && this.time >= this.duration) this.time = 0;
    // The next frame starts the clock: time spent paused is not played.
    this.last = null;
    this.refresh();
  }

  step(frames) {
    this.playing = false;
    const d = this.duration;
    this.time = (((this.time + frames * this.frameTime) % d) + d) % d;
    this.refresh();
  }

  setSpeed(speed) {
    this.speed = Math.min(SPEED_MAX, Math.max(SPEED_MIN, speed));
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
      if (e.target instanceof HTMLTextAreaElement || e.target instanceof HTMLSelectElement) return;
      if (e.ctrlKey || e.metaKey || e.altKey) return;
      // A focused slider keeps its own arrow keys (the speed slider changes speed, not the frame).
      const slider = e.target instanceof HTMLInputElement;
      if (slider && e.key.startsWith('Arrow')) return;
      // A focused button's own space press clicks it (toggling here too would undo that).
      if (e.target instanceof HTMLButtonElement && e.key === ' ') return;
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
