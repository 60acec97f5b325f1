/**
 * The page's side of decode-worker.ts: decoders that look like a DecoderSession (shape, decode, run, release) but
 * infer on the worker's thread, so the page keeps drawing and taking input while a motion decodes.
 *
 * Batching: decode() calls that wait while the decoder is busy (or arrive in the same task) and ask for the same
 * number of frames go to the worker as one run of B codes, [B, C] → [B, T, 3 + 6J] — the compare view's panels of
 * one length decode together. Every decoder allows it at equal lengths: the MLP's frames are independent, and the
 * Transformer's and ACTOR's rows attend only within themselves (no padding is needed when the lengths agree).
 *
 * Where no worker can start (no module workers, a policy that forbids them), decoders run on the page's thread as
 * before, with the same batching.
 */
import { ArtifactError } from '../manifest/errors';
import type { BackendChoice } from './backend';
import type { WorkerAnswer, WorkerRequest } from './decode-worker';
import { DecoderSession } from './session';
import type { DecodeResult, DecoderShape, OrtModule } from './session';

/** What the generator needs of a decoder, wherever it runs. */
export interface Decoder {
  readonly shape: DecoderShape;
  decode(code: Float32Array, frames: number): Promise<DecodeResult>;
  run(codes: Float32Array, batch: number, t: Float32Array): Promise<DecodeResult>;
  release(): Promise<void>;
}

export type DecoderFactory = (bytes: Uint8Array, shape: DecoderShape, file: string) => Promise<Decoder>;

type Pending = { code: Float32Array; frames: number; resolve: (r: DecodeResult) => void; reject: (e: unknown) => void };

/** Coalesces decode() calls of equal length into one run of the underlying decoder. */
export class BatchingDecoder implements Decoder {
  private pending: Pending[] = [];
  private busy = false;
  private scheduled = false;
  /** Codes per run, most recent last (the probe and tests read it). */
  readonly batches: number[] = [];

  constructor(
    readonly shape: DecoderShape,
    private readonly runner: (codes: Float32Array, batch: number, t: Float32Array) => Promise<DecodeResult>,
    private readonly releaser: () => Promise<void>,
  ) {}

  decode(code: Float32Array, frames: number): Promise<DecodeResult> {
    return new Promise((resolve, reject) => {
      this.pending.push({ code, frames, resolve, reject });
      this.schedule();
    });
  }

  run(codes: Float32Array, batch: number, t: Float32Array): Promise<DecodeResult> {
    return this.runner(codes, batch, t);
  }

  release(): Promise<void> {
    return this.releaser();
  }

  private schedule(): void {
    if (this.scheduled || this.busy) return;
    this.scheduled = true;
    setTimeout(() => {
      this.scheduled = false;
      void this.flush();
    }, 0);
  }

  private async flush(): Promise<void> {
    if (this.busy || this.pending.length === 0) return;
    this.busy = true;
    const items = this.pending.splice(0);
    const byLength = new Map<number, Pending[]>();
    for (const p of items) byLength.set(p.frames, [...(byLength.get(p.frames) ?? []), p]);
    for (const [frames, group] of byLength) {
      const C = this.shape.codeDim;
      const codes = new Float32Array(group.length * C);
      group.forEach((p, i) => codes.set(p.code, i * C));
      const t = Float32Array.from({ length: frames }, (_, i) => i);
      try {
        const { motion, inferenceMs } = await this.runner(codes, group.length, t);
        this.batches.push(group.length);
        if (this.batches.length > 64) this.batches.shift();
        const per = frames * this.shape.outputDim;
        group.forEach((p, i) => p.resolve({ motion: motion.slice(i * per, (i + 1) * per), inferenceMs }));
      } catch (err) {
        group.forEach((p) => p.reject(err));
      }
    }
    this.busy = false;
    if (this.pending.length) this.schedule();
  }
}

/** The decoder worker, started once; its decoders, or (where it cannot start) page-thread ones. */
export class DecoderWorker {
  private worker: Worker | null = null;
  private readonly calls = new Map<number, { resolve: (a: WorkerAnswer & { ok: true }) => void; reject: (e: unknown) => void }>();
  private nextCall = 1;
  private nextId = 1;
  private readonly ready: Promise<boolean>;

  /** `pageOrt`: the page's own runtime, used only when the worker cannot start. */
  constructor(
    backend: Promise<BackendChoice>,
    threads: number,
    private readonly pageOrt: () => Promise<OrtModule>,
  ) {
    try {
      this.worker = new Worker(new URL('./decode-worker.ts', import.meta.url), { type: 'module', name: 'inr-decoders' });
      this.worker.onmessage = (e: MessageEvent<WorkerAnswer>) => this.answer(e.data);
      this.worker.onerror = (e) => this.fail(new Error(`the decoder worker stopped (${e.message || 'it could not be loaded'})`));
    } catch {
      this.worker = null;
    }
    this.ready = this.worker
      ? backend.then((b) => this.request({ op: 'init', backend: b.backend, threads })).then(() => true, () => (this.worker?.terminate(), (this.worker = null), false))
      : Promise.resolve(false);
  }

  /** True when decoding runs in the worker (false: on the page's thread). */
  inWorker(): Promise<boolean> {
    return this.ready;
  }

  readonly create: DecoderFactory = async (bytes, shape, file) => {
    if (!(await this.ready) || !this.worker) {
      const session = await DecoderSession.create(await this.pageOrt(), bytes, shape, file);
      return new BatchingDecoder(shape, (c, b, t) => session.run(c, b, t), () => session.release());
    }
    const id = this.nextId++;
    await this.request({ op: 'create', id, bytes: bytes.slice(), codeDim: shape.codeDim, outputDim: shape.outputDim, file });
    const run = async (codes: Float32Array, batch: number, t: Float32Array): Promise<DecodeResult> => {
      const a = await this.request({ op: 'run', id, codes: codes.slice(), batch, t: t.slice() });
      return { motion: a.motion!, inferenceMs: a.inferenceMs! };
    };
    return new BatchingDecoder(shape, run, () => this.request({ op: 'release', id }).then(() => undefined));
  };

  private request(msg: DistributiveOmit<WorkerRequest, 'call'>): Promise<WorkerAnswer & { ok: true }> {
    const worker = this.worker;
    if (!worker) return Promise.reject(new Error('the decoder worker is not running'));
    const call = this.nextCall++;
    const full = { ...msg, call } as WorkerRequest;
    const transfer: Transferable[] = [];
    if (full.op === 'create') transfer.push(full.bytes.buffer);
    if (full.op === 'run') transfer.push(full.codes.buffer, full.t.buffer);
    return new Promise((resolve, reject) => {
      this.calls.set(call, { resolve, reject });
      worker.postMessage(full, transfer);
    });
  }

  private answer(a: WorkerAnswer): void {
    const c = this.calls.get(a.call);
    if (!c) return;
    this.calls.delete(a.call);
    if (a.ok) return c.resolve(a);
    const e = a.error;
    const err = e.file !== undefined && e.problem !== undefined ? new ArtifactError(e.file, e.problem) : Object.assign(new Error(e.message), { name: e.name });
    c.reject(err);
  }

  private fail(err: Error): void {
    for (const c of this.calls.values()) c.reject(err);
    this.calls.clear();
  }
}

type DistributiveOmit<T, K extends PropertyKey> = T extends unknown ? Omit<T, K> : never;
