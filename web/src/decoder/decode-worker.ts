/// <reference lib="webworker" />
/**
 * The decoders' thread: owns onnxruntime-web and every decoder's session, so an inference never blocks the page's
 * drawing or input (docs/performance.md, "Browser: dragging the length slider"). The page talks to it through
 * worker-decoder.ts; one message in, one answer out, matched by `call`.
 */
import { ArtifactError } from '../manifest/errors';
import type { Backend } from './backend';
import { loadOrt } from './ort-load';
import { DecoderSession } from './session';
import type { OrtModule } from './session';

export type WorkerRequest =
  | { op: 'init'; call: number; backend: Backend; threads: number }
  | { op: 'create'; call: number; id: number; bytes: Uint8Array; codeDim: number; outputDim: number; file: string }
  | { op: 'run'; call: number; id: number; codes: Float32Array; batch: number; t: Float32Array }
  | { op: 'release'; call: number; id: number };

export type WorkerAnswer =
  | { call: number; ok: true; motion?: Float32Array; inferenceMs?: number }
  | { call: number; ok: false; error: { name: string; message: string; file?: string; problem?: string } };

let runtime: Promise<OrtModule> | null = null;
const sessions = new Map<number, DecoderSession>();

async function handle(req: WorkerRequest): Promise<WorkerAnswer> {
  switch (req.op) {
    case 'init':
      runtime ??= loadOrt(req.backend, req.threads);
      await runtime;
      return { call: req.call, ok: true };
    case 'create': {
      if (!runtime) throw new Error('the decoder worker was not initialised');
      const session = await DecoderSession.create(await runtime, req.bytes, { codeDim: req.codeDim, outputDim: req.outputDim }, req.file);
      sessions.set(req.id, session);
      return { call: req.call, ok: true };
    }
    case 'run': {
      const session = sessions.get(req.id);
      if (!session) throw new Error(`no decoder session ${req.id} in the worker`);
      const { motion, inferenceMs } = await session.run(req.codes, req.batch, req.t);
      return { call: req.call, ok: true, motion, inferenceMs };
    }
    case 'release':
      await sessions.get(req.id)?.release();
      sessions.delete(req.id);
      return { call: req.call, ok: true };
  }
}

self.onmessage = (event: MessageEvent<WorkerRequest>) => {
  const req = event.data;
  handle(req).then(
    (answer) => self.postMessage(answer, answer.ok && answer.motion ? [answer.motion.buffer] : []),
    (err: unknown) => {
      const e = err instanceof Error ? err : new Error(String(err));
      const error = e instanceof ArtifactError ? { name: e.name, message: e.message, file: e.file, problem: e.problem } : { name: e.name, message: e.message };
      self.postMessage({ call: req.call, ok: false, error } satisfies WorkerAnswer);
    },
  );
};
