/**
 * Benchmark hooks for `npm run bench` (window.inrMotionBench; docs/performance.md): decode timings of any ONNX
 * file under any session options, taken round-robin so every contender meets the same neighbours, and the
 * JS post-processing (6D → matrix, FK) of a decoded motion. Nothing in the app calls these.
 */
import type * as Ort from 'onnxruntime-web';
import { forwardKinematics } from '../kinematics/fk';
import type { Skeleton } from '../kinematics/skeleton';
import { DecoderSession } from '../decoder/session';
import type { OrtModule } from '../decoder/session';

export interface BenchContender {
  name: string;
  /** URL of an ONNX file (served next to the app). */
  url: string;
  options?: Ort.InferenceSession.SessionOptions;
  /** Codes decoded in one run (the compare view's panels in one batch). */
  batch?: number;
}

export interface DecoderBench {
  /**
   * ms per run of each contender, `runs` rounds of one run each (after 10 warm-up rounds), and the ms each
   * session took to create and warm up (graph optimisation, constant folding, weight packing).
   */
  compare: (contenders: BenchContender[], codeDim: number, outputDim: number, frames: number, runs: number) => Promise<{ times: Record<string, number[]>; createMs: Record<string, number> }>;
  /** ms of forwardKinematics on one decoded `frames`-frame motion of `url` (mean of 10 calls), `runs` times. */
  postprocess: (url: string, codeDim: number, outputDim: number, frames: number, runs: number) => Promise<number[]>;
}

declare global {
  interface Window {
    inrMotionBench?: DecoderBench;
  }
}

/** `ort`: the page thread's runtime, started on the benchmark's first call (the app decodes in its worker). */
export function installDecoderBench(ort: () => Promise<OrtModule>, skeleton: Skeleton): void {
  /** A contender's session, and the ms its creation and warm-up took (the download not included). */
  const open = async (c: BenchContender, codeDim: number, outputDim: number) => {
    const bytes = new Uint8Array(await (await fetch(c.url)).arrayBuffer());
    const runtime = await ort();
    const t0 = performance.now();
    const session = await DecoderSession.create(runtime, bytes, { codeDim, outputDim }, c.url, 60, c.options);
    return { session, createMs: performance.now() - t0 };
  };
  window.inrMotionBench = {
    async compare(contenders, codeDim, outputDim, frames, runs) {
      const sessions = [];
      const createMs: Record<string, number> = {};
      for (const c of contenders) {
        const opened = await open(c, codeDim, outputDim);
        sessions.push(opened.session);
        createMs[c.name] = opened.createMs;
      }
      const t = Float32Array.from({ length: frames }, (_, i) => i);
      const codes = contenders.map((c) => new Float32Array((c.batch ?? 1) * codeDim).fill(0.1));
      const out: Record<string, number[]> = Object.fromEntries(contenders.map((c) => [c.name, []]));
      for (let r = -10; r < runs; r++) {
        for (let i = 0; i < sessions.length; i++) {
          const { inferenceMs } = await sessions[i]!.run(codes[i]!, contenders[i]!.batch ?? 1, t);
          if (r >= 0) out[contenders[i]!.name]!.push(inferenceMs);
        }
      }
      await Promise.all(sessions.map((s) => s.release()));
      return { times: out, createMs };
    },
    async postprocess(url, codeDim, outputDim, frames, runs) {
      const { session } = await open({ name: 'post', url }, codeDim, outputDim);
      const { motion } = await session.decode(new Float32Array(codeDim).fill(0.1), frames);
      await session.release();
      const out: number[] = [];
      for (let r = -20; r < runs; r++) {
        const t0 = performance.now();
        for (let k = 0; k < 10; k++) forwardKinematics(skeleton, motion, frames);
        if (r >= 0) out.push((performance.now() - t0) / 10);
      }
      return out;
    },
  };
}
