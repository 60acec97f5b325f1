// The decoders' batching (web/src/decoder/worker-decoder.ts): decode() calls of one length that meet while the
// decoder is busy, or in one task, run as one batch of B codes in the real onnxruntime-web session of every
// shipped decoder, and each caller gets exactly its own rows — the same motion a lone decode gives (1e-5).
import * as ort from 'onnxruntime-web';
import { beforeAll, describe, expect, it } from 'vitest';
import { DecoderSession } from '../../web/src/decoder/session';
import { BatchingDecoder } from '../../web/src/decoder/worker-decoder';
import { ModelFolder } from '../../web/src/manifest/model-folder';
import { DirSource, MODEL_DIR } from './helpers';

let model: ModelFolder;
const sessions = new Map<string, DecoderSession>();
beforeAll(async () => {
  ort.env.wasm.numThreads = 1;
  model = await ModelFolder.open(new DirSource(MODEL_DIR));
  for (const d of model.manifest.decoders) {
    const bytes = await model.onnxBytes(d.id);
    sessions.set(d.id, await DecoderSession.create(ort, bytes, { codeDim: d.code_dim, outputDim: d.output_dim }, d.onnx.file));
  }
});

const code = (dim: number, k: number) => Float32Array.from({ length: dim }, (_, i) => Math.sin(0.37 * i + 1.3 * k) * 0.8);
const worst = (a: Float32Array, b: Float32Array) => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i]!)), 0);

describe('BatchingDecoder', () => {
  for (const id of ['mlp', 'transformer', 'actor']) {
    it(`${id}: equal lengths asked at once decode as one batch; every caller gets its own motion`, async () => {
      const s = sessions.get(id);
      if (!s) return expect(model.manifest.decoders.map((d) => d.id)).not.toContain(id);
      const runs: number[] = [];
      const dec = new BatchingDecoder(s.shape, (c, b, t) => (runs.push(b), s.run(c, b, t)), () => Promise.resolve());
      const C = s.shape.codeDim;
      const lengths = [45, 45, 45, 45, 80, 45];
      const got = await Promise.all(lengths.map((L, k) => dec.decode(code(C, k), L)));
      expect(runs.sort()).toEqual([1, 5]); // the five 45-frame panels in one run, the 80-frame one alone
      expect(dec.batches.sort()).toEqual([1, 5]);
      for (const [k, L] of lengths.entries()) {
        const alone = await s.decode(code(C, k), L);
        expect(got[k]!.motion.length).toBe(L * s.shape.outputDim);
        expect(worst(got[k]!.motion, alone.motion)).toBeLessThan(1e-5);
      }
    });
  }

  it('decodes that arrive while a run is in flight go together in the next run', async () => {
    const s = sessions.get('mlp')!;
    const runs: number[] = [];
    const dec = new BatchingDecoder(s.shape, (c, b, t) => (runs.push(b), s.run(c, b, t)), () => Promise.resolve());
    const first = dec.decode(code(s.shape.codeDim, 0), 60);
    await new Promise((r) => setTimeout(r, 0)); // the first run has started
    const later = [1, 2, 3].map((k) => dec.decode(code(s.shape.codeDim, k), 60));
    await Promise.all([first, ...later]);
    expect(runs).toEqual([1, 3]);
  });

  it('a failed run fails every caller of its batch, and the decoder goes on', async () => {
    const s = sessions.get('mlp')!;
    let fail = true;
    const dec = new BatchingDecoder(s.shape, (c, b, t) => (fail ? Promise.reject(new Error('boom')) : s.run(c, b, t)), () => Promise.resolve());
    const C = s.shape.codeDim;
    const both = [dec.decode(code(C, 0), 30), dec.decode(code(C, 1), 30)];
    for (const p of both) await expect(p).rejects.toThrow('boom');
    fail = false;
    await expect(dec.decode(code(C, 2), 30)).resolves.toHaveProperty('motion');
  });
});
