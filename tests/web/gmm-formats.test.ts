// The browser decodes and samples every stored GMM form (full and diagonal covariance, formats 1, 2 and 3,
// interval and length-conditional files) as Python does: tests/vectors/gmm_formats.json, written by
// `python -m inrmotion.export.vectors`.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { gmmSchema } from '../../web/src/manifest/schema';
import type { GmmFile } from '../../web/src/manifest/schema';
import { decodeGmm, pickInterval } from '../../web/src/sampler/gmm';
import type { ActionGmm } from '../../web/src/sampler/gmm';
import { chooseComponent, conditionalWeights, sampleCode } from '../../web/src/sampler/sample';

interface FormatCase { file: string; length: number; clamped_length: number; seed: number; interval: number; component: number; u: number; weights: number[]; beta: number[]; code: number[] }
const vectors = JSON.parse(readFileSync('tests/vectors/gmm_formats.json', 'utf8')) as {
  files: Record<string, unknown>;
  cases: FormatCase[];
};

describe('GMM forms of tests/vectors/gmm_formats.json', () => {
  it('has full, diagonal, format-1, format-2 and length-conditional files', () => {
    expect(Object.keys(vectors.files).sort()).toEqual(['diag', 'format_1_full', 'format_2_diag', 'full', 'length_diag', 'length_full']);
  });

  it('decodes each form to its factor kind and conditioning', () => {
    const names = ['full', 'diag', 'format_1_full', 'format_2_diag', 'length_full', 'length_diag'];
    const got = names.map((name) => {
      const g = decodeGmm(gmmSchema.parse(vectors.files[name]), name);
      return `${g.intervals[0]!.components[0]!.factor.kind}/${g.conditioning}`;
    });
    expect(got).toEqual(['full/intervals', 'diag/intervals', 'full/intervals', 'diag/intervals', 'full/length', 'diag/length']);
    const lf = decodeGmm(gmmSchema.parse(vectors.files['length_full']), 'length_full');
    expect(lf.lengthStandardisation).toEqual({ mean: 70, scale: 25 });
    expect([lf.minLength, lf.maxLength]).toEqual([30, 120]); // the slider's range: the one interval
    expect(lf.intervals[0]!.components.map((c) => [c.lengthMean, c.lengthScale, c.slope?.length])).toEqual([[-1.2, 0.5, 6], [0.4, 0.8, 6], [0, 1, 6]]);
    const ld = decodeGmm(gmmSchema.parse(vectors.files['length_diag']), 'length_diag');
    expect(ld.intervals[0]!.components.map((c) => c.slope?.length)).toEqual([6, 6, 6]); // a diagonal file with slopes
  });

  for (const c of vectors.cases) {
    it(`${c.file} L=${c.length} seed=${c.seed}`, () => {
      const gmm = decodeGmm(gmmSchema.parse(vectors.files[c.file]), c.file);
      const s = sampleCode(gmm, c.length, c.seed);
      expect([s.length, s.interval, s.component, s.u]).toEqual([c.clamped_length, c.interval, c.component, c.u]);
      const maxDiff = (got: ArrayLike<number>, want: number[]) => {
        expect(got.length).toBe(want.length);
        return want.reduce((m, v, i) => Math.max(m, Math.abs(got[i]! - v)), 0);
      };
      expect(maxDiff(s.weights, c.weights)).toBeLessThanOrEqual(1e-12);
      expect(maxDiff(s.beta, c.beta)).toBeLessThanOrEqual(1e-12);
      // The code goes to the decoder as float32: against Python's binary64 code, to within float32 rounding
      // of a value that agrees to 1e-12.
      expect(maxDiff(s.code, Array.from(Float32Array.from(c.code)))).toBeLessThanOrEqual(1e-12);
    });
  }

  it('a diagonal file must carry scales, a format-2 file its covariance', () => {
    const diag = structuredClone(vectors.files['diag']) as GmmFile;
    delete diag.intervals[1]!.components[0]!.scale;
    const missing = gmmSchema.safeParse(diag);
    expect(missing.success).toBe(false);
    expect(JSON.stringify(missing.error?.issues)).toMatch(/"intervals",1,"components",0,"scale"/);
    const full = structuredClone(vectors.files['full']) as GmmFile;
    delete full.covariance;
    expect(JSON.stringify(gmmSchema.safeParse(full).error?.issues)).toMatch(/covariance/);
  });

  it('"add" needs alpha_dim = beta_dim; "concat" does not', () => {
    const add = gmmSchema.parse(vectors.files['diag']);
    const short = { ...add, alpha_dim: 5, alpha_mean: add.alpha_mean.slice(0, 5) };
    expect(() => decodeGmm(short, 'walk.json')).toThrow('walk.json: composition "add" needs alpha_dim = beta_dim, got 5 and 6');
    const concat = gmmSchema.parse(vectors.files['full']);
    expect(decodeGmm({ ...concat, alpha_dim: 5, alpha_mean: concat.alpha_mean.slice(0, 5) }, 'walk.json').alphaDim).toBe(5);
  });

  for (const [name, field] of [['full', 'mean'], ['full', 'cholesky'], ['length_full', 'slope']] as const) {
    it(`a truncated ${field} names the field and its size`, () => {
      const g = structuredClone(vectors.files[name]) as GmmFile;
      const comp = g.intervals[0]!.components[0]! as Record<string, unknown>;
      comp[field] = (comp[field] as string).slice(0, 8);
      const size = field === 'cholesky' ? 'beta_dim·\\(beta_dim\\+1\\)/2' : 'beta_dim';
      expect(() => decodeGmm(gmmSchema.parse(g), 'walk.json')).toThrow(new RegExp(`^walk\\.json: intervals\\.0\\.components\\.0\\.${field}: .*${size}`));
    });
  }

  it('a truncated diagonal factor names the component', () => {
    const diag = structuredClone(vectors.files['diag']) as GmmFile;
    diag.intervals[0]!.components[1]!.scale = diag.intervals[0]!.components[1]!.scale!.slice(0, 8);
    expect(() => decodeGmm(gmmSchema.parse(diag), 'walk.json')).toThrow(/walk\.json: intervals\.0\.components\.1\.scale: expected 6 float16/);
  });
});

// The Python versions: tests/python/test_generative_sampler.py (test_choose_component_edges) and
// tests/python/test_generative_intervals.py (test_select_interval_nearest_midpoint_ties_to_lower_and_clamping).
describe('component and interval choice at the edges', () => {
  const load = (name: string): ActionGmm => decodeGmm(gmmSchema.parse(vectors.files[name]), name);

  it('u on a cumulative-weight boundary takes the next component (u < c is strict)', () => {
    expect(chooseComponent([0.25, 0.75], 0)).toBe(0);
    expect(chooseComponent([0.25, 0.75], 0.25)).toBe(1);
    expect(chooseComponent([0.25, 0.25, 0.5], 0.5)).toBe(2);
    expect(chooseComponent([0.5, 0.5 - 1e-12], 1 - 2 ** -32)).toBe(1); // rounding short of 1 → the last
  });

  it('a zero-weight component is never chosen', () => {
    expect(chooseComponent([0, 1], 0)).toBe(1);
    expect(chooseComponent([0.5, 0, 0.5], 0.5)).toBe(2);
  });

  it('in a length file a zero-weight component gets π = 0 whatever the length, and is never drawn', () => {
    const g = load('length_full');
    const comps = g.intervals[0]!.components;
    expect(comps[2]!.weight).toBe(0);
    // ℓ = μ_ℓ2 = 0 (L = 70) is where component 2's density peaks: still exactly 0.
    for (const L of [30, 70, 120]) {
      const pi = conditionalWeights(comps, (L - 70) / 25);
      expect(pi[2]).toBe(0);
      expect(pi[0]! + pi[1]!).toBeCloseTo(1, 15);
    }
    for (const name of ['length_full', 'length_diag']) {
      for (let seed = 0; seed < 400; seed++) expect(sampleCode(load(name), 70, seed).component).not.toBe(2);
    }
  });

  it('length-file weights follow π, not w: the component mix moves with the length', () => {
    const g = load('length_full');
    const share0 = (L: number) => {
      let n = 0;
      for (let seed = 0; seed < 400; seed++) n += sampleCode(g, L, seed).component === 0 ? 1 : 0;
      return n / 400;
    };
    // π_0 is 0.90 at L = 30 and ~0 at L = 120, while w_0 = 0.25 at every length.
    expect(share0(30)).toBeGreaterThan(0.8);
    expect(share0(120)).toBeLessThan(0.02);
  });

  it('a length exactly between two interval midpoints takes the lower index', () => {
    const g: ActionGmm = { ...load('full'), intervals: [[30, 60], [50, 80], [70, 150]].map(([start, end]) => ({ start: start!, end: end!, components: [] })) };
    expect([30, 52, 55, 56, 75, 150].map((L) => pickInterval(g, L))).toEqual([0, 0, 0, 1, 1, 2]);
    expect(pickInterval(g, 151)).toBe(-1);
  });
});
