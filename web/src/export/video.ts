/**
 * Video out: the viewer rendered frame by frame at the motion's frame rate and encoded with WebCodecs through
 * mediabunny — MP4 (H.264) where the browser can encode it, else WebM (VP9, then VP8). Frames are drawn on
 * demand, never captured in real time, so a slow machine takes longer but drops nothing.
 */
import {
  BufferTarget, CanvasSource, Mp4OutputFormat, Output, QUALITY_HIGH, WebMOutputFormat, getFirstEncodableVideoCodec,
  type VideoCodec,
} from 'mediabunny';

export interface VideoJob {
  /** Frames to write (one pass of the motion × repeats) at `fps`. */
  frames: number;
  fps: number;
  /** Size of the written video (made even: H.264 wants even sizes). */
  width: number;
  height: number;
  /** Draws frame `i` into `target` (a 2D canvas of the video's size). */
  draw: (i: number, target: CanvasRenderingContext2D) => void;
  onProgress?: (done: number, total: number) => void;
  signal?: AbortSignal;
}

export interface Video {
  blob: Blob;
  container: 'mp4' | 'webm';
  codec: VideoCodec;
  frames: number;
  width: number;
  height: number;
}

export class RecordingCancelled extends Error {
  constructor() {
    super('Recording cancelled.');
  }
}

/** The first codec this browser encodes at this size: H.264 in MP4, else VP9 / VP8 in WebM. */
export async function chooseCodec(width: number, height: number): Promise<{ codec: VideoCodec; container: 'mp4' | 'webm' } | null> {
  if (typeof VideoEncoder === 'undefined') return null;
  const codec = await getFirstEncodableVideoCodec(['avc', 'vp9', 'vp8'], { width, height, quality: QUALITY_HIGH });
  return codec ? { codec, container: codec === 'avc' ? 'mp4' : 'webm' } : null;
}

const even = (n: number) => Math.max(2, Math.floor(n / 2) * 2);

export async function recordVideo(job: VideoJob): Promise<Video> {
  const width = even(job.width), height = even(job.height);
  const choice = await chooseCodec(width, height);
  if (!choice) throw new Error('This browser cannot encode video (no WebCodecs VideoEncoder for H.264, VP9 or VP8); try a recent Chrome, Edge or Firefox.');
  const canvas = document.createElement('canvas');
  [canvas.width, canvas.height] = [width, height];
  const ctx = canvas.getContext('2d')!;
  const output = new Output({ format: choice.container === 'mp4' ? new Mp4OutputFormat({ fastStart: 'in-memory' }) : new WebMOutputFormat(), target: new BufferTarget() });
  // A key frame every second keeps seeking in players cheap.
  const source = new CanvasSource(canvas, { codec: choice.codec, bitrate: QUALITY_HIGH, keyFrameInterval: 1 });
  output.addVideoTrack(source, { frameRate: job.fps });
  await output.start();
  try {
    for (let i = 0; i < job.frames; i++) {
      if (job.signal?.aborted) throw new RecordingCancelled();
      job.draw(i, ctx);
      await source.add(i / job.fps, 1 / job.fps);
      job.onProgress?.(i + 1, job.frames);
    }
    if (job.signal?.aborted) throw new RecordingCancelled();
    await output.finalize();
  } catch (err) {
    await output.cancel().catch(() => undefined);
    throw err;
  }
  const buffer = (output.target as BufferTarget).buffer!;
  const type = choice.container === 'mp4' ? 'video/mp4' : 'video/webm';
  return { blob: new Blob([buffer], { type }), container: choice.container, codec: choice.codec, frames: job.frames, width, height };
}
