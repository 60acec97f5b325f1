// The browser decodes and samples every stored GMM form (full and diagonal covariance, format 1 and 2) as
// Python does: tests/vectors/gmm_formats.json, written by `python -m inrmotion.export.vectors`.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { gmmSchema } from '../../web/src/manifest/schema';
import type { GmmFile } from '../../web/src/manifest/schema';
import { decodeGmm } from '../../web/src/sampler/gmm';
import { sampleCode } from '../../web/src/sampler/sample';

interface FormatCase { file: string; length: number; seed: number; interval: number; component: number; u: number; beta: number[]; code: number[] }
const vectors = JSON.parse(readFileSync('tests/vectors/gmm_formats.json', 'utf8')) as {
  files: Record<string, unknown>;
  cases: FormatCase[];
};

describe('GMM forms of tests/vectors/gmm_formats.json', () => {
  it('has a full, a diagonal and a format-1 file', () => {
    expect(Object.keys(vectors.files).sort()).toEqual(['diag', 'format_1_full', 'full']);
  });

  it('decodes each form to its factor kind', () => {
    const kind = (name: string) => decodeGmm(gmmSchema.parse(vectors.files[name]), name).intervals[0]!.components[0]!.factor.kind;
    expect([kind('full'), kind('diag'), kind('format_1_full')]).toEqual(['full', 'diag', 'full']);
  });

  for (const c of vectors.cases) {
    it(`${c.file} L=${c.length} seed=${c.seed}`, () => {
      const gmm = decodeGmm(gmmSchema.parse(vectors.files[c.file]), c.file);
      const s = sampleCode(gmm, c.length, c.seed);
      expect([s.interval, s.component, s.u]).toEqual([c.interval, c.component, c.u]);
      let m = 0;
      c.beta.forEach((v, i) => (m = Math.max(m, Math.abs(s.beta[i]! - v))));
      expect(m).toBeLessThan(1e-12);
      expect(Array.from(s.code)).toEqual(Array.from(Float32Array.from(c.code)));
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

  it('a truncated diagonal factor names the component', () => {
    const diag = structuredClone(vectors.files['diag']) as GmmFile;
    diag.intervals[0]!.components[1]!.scale = diag.intervals[0]!.components[1]!.scale!.slice(0, 8);
    expect(() => decodeGmm(gmmSchema.parse(diag), 'walk.json')).toThrow(/walk\.json: intervals\.0\.components\.1\.scale: expected 6 float16/);
  });
});
