/**
 * The Video group: loops, Record, and while recording a progress bar with Cancel. It only gathers the
 * request and shows progress; app/record-view.ts renders and encodes.
 */
import { byId } from './dom';

export type StartRecording = (repeats: number, signal: AbortSignal, onProgress: (done: number, total: number) => void) => Promise<string>;

export class VideoControls {
  private readonly record = byId<HTMLButtonElement>('record-video');
  private readonly repeats = byId<HTMLSelectElement>('video-repeats');
  private readonly progress = byId('video-progress');
  private readonly bar = byId<HTMLProgressElement>('video-bar');
  private readonly status = byId('video-status');
  private controller: AbortController | null = null;

  constructor(start: StartRecording) {
    byId('video-cancel').addEventListener('click', () => this.controller?.abort());
    this.record.addEventListener('click', () => {
      if (this.controller) return;
      const controller = (this.controller = new AbortController());
      this.record.disabled = true;
      this.progress.hidden = false;
      this.bar.value = 0;
      this.status.textContent = 'Rendering…';
      const onProgress = (done: number, total: number) => {
        this.bar.max = total;
        this.bar.value = done;
        this.status.textContent = `Frame ${done} / ${total}`;
      };
      start(Number(this.repeats.value) || 1, controller.signal, onProgress).then(
        (message) => this.finish(message),
        (err: unknown) => this.finish(controller.signal.aborted ? 'Recording cancelled.' : `Recording failed: ${err instanceof Error ? err.message : String(err)}`),
      );
    });
  }

  private finish(message: string): void {
    this.controller = null;
    this.record.disabled = false;
    this.progress.hidden = true;
    byId('video-result').textContent = message;
  }
}
