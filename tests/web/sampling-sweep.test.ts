// The browser's sampler at every slider position: every integer length of every action's range, both GMM
// decoders, two seeds, against Python's tests/vectors/sampling_sweep.json (component exactly, β to 1e-9). The
// untrained lengths are where §4b step 4's bound acts; Python's tests/python/test_generative_length_bound.py
// shows the codes drawn there stay near the data, so matching Python here carries that over to the app.
import { beforeAll, describe, expect, it } from 'vitest';
import { ModelFolder } from '../../web/src/manifest/model-folder';
import { boundedOffset, EXTRAPOLATION_BOUND, roundLength, sampleCode } from '../../web/src/sampler/sample';
import { DirSource, MODEL_DIR, vectors } from './helpers';

type Row = [string, string, number, number, number, ...number[]];
const { rows } = vectors<{ rows: Row[] }>('sampling_sweep.json');

let model: ModelFolder;
beforeAll(async () => {
  model = await ModelFolder.open(new DirSource(MODEL_DIR));
});

describe('sampler at every slider length (tests/vectors/sampling_sweep.json)', () => {
  it('covers every length of every action for every GMM decoder', () => {
    const decoders = model.manifest.decoders.filter((d) => !d.prior).map((d) => d.id);
    for (const d of decoders) {
      for (const a of model.manifest.actions) {
        const lengths = new Set(rows.filter((r) => r[0] === d && r[1] === a.name).map((r) => r[2]));
        expect(lengths.size).toBe(a.max_length - a.min_length + 1);
      }
    }
  });

  for (const decoder of ['mlp', 'transformer']) {
    it(`${decoder}: component and β match Python at every length`, async () => {
      const mismatches: string[] = [];
      let worst = 0;
      for (const [d, action, length, seed, component, ...beta] of rows) {
        if (d !== decoder) continue;
        const s = sampleCode(await model.gmm(d, action), length, seed);
        if (s.component !== component) mismatches.push(`${action} L=${length} seed=${seed}: component ${s.component} != ${component}`);
        for (let i = 0; i < beta.length; i++) worst = Math.max(worst, Math.abs(s.beta[i]! - beta[i]!));
      }
      expect(mismatches).toEqual([]);
      expect(worst).toBeLessThan(1e-9);
    });
  }

  it('bounds the length offset at √3 length scales and rounds a half up', () => {
    expect(EXTRAPOLATION_BOUND).toBe(Math.sqrt(3));
    const c = { lengthMean: 0.5, lengthScale: 0.2 } as Parameters<typeof boundedOffset>[0];
    expect(boundedOffset(c, 0.6)).toBeCloseTo(0.1, 15);
    expect(boundedOffset(c, 3)).toBe(Math.sqrt(3) * 0.2);
    expect(boundedOffset(c, -3)).toBe(-Math.sqrt(3) * 0.2);
    expect([59.5, 60.49, 60.5, -0.5, 0.5].map(roundLength)).toEqual([60, 60, 61, 0, 1]);
    expect(() => roundLength(Number.NaN)).toThrow(/not a finite number/);
  });
});
