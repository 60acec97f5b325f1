/**
 * Records what the viewer shows (one panel, compare, gallery) to a video file: the app's own loop stops
 * drawing, every frame is rendered at t = i / fps (the motion's rate, looped `repeats` times), copied with the
 * panels' labels into the video's canvas, and encoded (export/video.ts). The clock is left where it was.
 */
import type { WebGLRenderer } from 'three';
import { saveBlob } from '../export/download';
import type { Video } from '../export/video';
import type { PanelView } from '../views/panel-view';

export interface RecordRequest {
  repeats: number;
  name: string;
  showTrail: boolean;
  onProgress: (done: number, total: number) => void;
  signal: AbortSignal;
}

export class ViewRecorder {
  /** True while a recording owns the canvas (the app's loop must not draw). */
  busy = false;

  constructor(private readonly renderer: WebGLRenderer, private readonly view: PanelView, private readonly fps: () => number) {}

  async record(req: RecordRequest): Promise<Video & { name: string }> {
    const frames = this.view.frameCount();
    if (frames === 0) throw new Error('Nothing to record yet: wait until the motion is generated.');
    const fps = this.fps();
    const gl = this.renderer.domElement;
    const scale = gl.width / gl.clientWidth;
    this.busy = true;
    try {
      // The encoder and muxer load on the first recording: they stay out of the start-up bundle.
      const { recordVideo } = await import('../export/video');
      const captions = this.view.captions();
      const video = await recordVideo({
        frames: frames * req.repeats,
        fps,
        width: gl.width,
        height: gl.height,
        signal: req.signal,
        onProgress: req.onProgress,
        draw: (i, ctx) => {
          // The first frame snaps the follow camera; after that it glides as it does on screen.
          this.view.render((i % frames) / fps, i === 0 ? Infinity : 1 / fps, req.showTrail);
          ctx.drawImage(gl, 0, 0, ctx.canvas.width, ctx.canvas.height, 0, 0, ctx.canvas.width, ctx.canvas.height);
          drawCaptions(ctx, captions, scale);
        },
      });
      const name = `${req.name}.${video.container}`;
      saveBlob(video.blob, name);
      return { ...video, name };
    } finally {
      this.busy = false;
    }
  }
}

function drawCaptions(ctx: CanvasRenderingContext2D, captions: ReturnType<PanelView['captions']>, scale: number): void {
  ctx.save();
  ctx.scale(scale, scale);
  for (const c of captions) {
    if (c.w < 2 || c.h < 2) continue;
    ctx.font = '600 14px system-ui, sans-serif';
    const w = Math.max(ctx.measureText(c.title).width, (ctx.font = '12px system-ui, sans-serif', ctx.measureText(c.details).width)) + 20;
    ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
    ctx.fillRect(c.x + 12, c.y + 12, w, 44);
    ctx.fillStyle = '#1c2130';
    ctx.font = '600 14px system-ui, sans-serif';
    ctx.fillText(c.title, c.x + 22, c.y + 31);
    ctx.fillStyle = '#566074';
    ctx.font = '12px system-ui, sans-serif';
    ctx.fillText(c.details, c.x + 22, c.y + 48);
  }
  ctx.restore();
}
