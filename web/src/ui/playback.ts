/** Playback controls bound to the shared clock: play/pause, steps, timeline scrubbing, speed, loop. */
import { Clock, SPEEDS } from '../player/clock';
import { byId } from './dom';

export class PlaybackBar {
  private readonly play = byId<HTMLButtonElement>('play');
  private readonly timeline = byId<HTMLInputElement>('timeline');
  private readonly timeOut = byId<HTMLOutputElement>('time-out');
  private readonly speed = byId<HTMLSelectElement>('speed');
  private readonly loop = byId<HTMLInputElement>('loop');
  private scrubbing = false;
  private shownFrame = -1;
  private shownTotal = -1;

  constructor(private readonly clock: Clock) {
    this.play.addEventListener('click', () => clock.toggle());
    byId('step-back').addEventListener('click', () => clock.step(-1));
    byId('step-forward').addEventListener('click', () => clock.step(1));
    for (const s of SPEEDS) this.speed.append(new Option(`${s}×`, String(s), s === 1, s === clock.speed));
    this.speed.addEventListener('change', () => clock.setSpeed(Number(this.speed.value)));
    this.loop.addEventListener('change', () => clock.setLoop(this.loop.checked));
    // A press on the scrubber pauses where it lands, also when it lands on the thumb's own frame: that fires
    // no 'input', and playback would run on under a scrubber that stops following the clock while pressed.
    this.timeline.addEventListener('pointerdown', () => {
      this.scrubbing = true;
      clock.setPlaying(false);
    });
    // A touch that the browser takes over (a scroll) ends in pointercancel, not pointerup.
    for (const end of ['pointerup', 'pointercancel'] as const) window.addEventListener(end, () => (this.scrubbing = false));
    this.timeline.addEventListener('input', () => {
      clock.setPlaying(false);
      clock.seek(Number(this.timeline.value) / clock.fps);
    });
    clock.onChange(() => this.syncButtons());
    this.syncButtons();
  }

  private syncButtons(): void {
    this.play.dataset['playing'] = String(this.clock.playing);
    this.play.setAttribute('aria-label', this.clock.playing ? 'Pause' : 'Play');
    this.loop.checked = this.clock.loop;
    this.speed.value = String(this.clock.speed);
  }

  /** Called every animation frame; touches the DOM only when the shown frame changes. */
  sync(): void {
    const total = Math.round(this.clock.duration * this.clock.fps) + 1;
    const frame = Math.min(total - 1, Math.round(this.clock.frame));
    if (frame === this.shownFrame && total === this.shownTotal) return;
    this.shownFrame = frame;
    this.shownTotal = total;
    this.timeline.max = String(total - 1);
    if (!this.scrubbing) this.timeline.value = String(frame);
    this.timeline.setAttribute('aria-valuetext', `frame ${frame + 1} of ${total}`);
    this.timeOut.textContent = `${frame + 1} / ${total} · ${(frame / this.clock.fps).toFixed(2)} s`;
  }
}
