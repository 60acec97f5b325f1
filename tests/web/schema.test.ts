// The schemas accept the shipped files and reject each malformed variant of them, naming the field;
// the loader rejects missing, truncated, altered and non-JSON files, naming the file.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { ArtifactError } from '../../web/src/manifest/errors';
import { ModelFolder, parseJson } from '../../web/src/manifest/model-folder';
import { gmmSchema, manifestSchema, realSamplesSchema, skeletonSchema } from '../../web/src/manifest/schema';
import type { GmmFile, Manifest } from '../../web/src/manifest/schema';
import { decodeGmm } from '../../web/src/sampler/gmm';
import { DirSource, MODEL_DIR, modelJson, vectors } from './helpers';

type Json = any; // eslint-disable-line @typescript-eslint/no-explicit-any -- mutated copies of real files
const manifest = modelJson<Manifest>('manifest.json');
const firstGmmRef = Object.values(manifest.decoders[0]!.gmm)[0]!;
const gmm = modelJson<GmmFile>(firstGmmRef.file);
const skeleton = modelJson('skeleton.json');
const copy = <T>(v: T): Json => structuredClone(v);
const bytes = (v: unknown) => new TextEncoder().encode(JSON.stringify(v));

function rejects(schema: { safeParse: (v: unknown) => { success: boolean } }, data: unknown, field: RegExp): void {
  const name = 'file.json';
  let message = '';
  try {
    parseJson(bytes(data), schema as never, name);
  } catch (err) {
    expect(err).toBeInstanceOf(ArtifactError);
    message = (err as Error).message;
  }
  expect(message, 'rejected').toMatch(/^file\.json: does not match its schema: /);
  expect(message).toMatch(field);
}

describe('the shipped files pass their schemas', () => {
  it('manifest, skeleton, a GMM file and real_samples', () => {
    expect(manifestSchema.safeParse(manifest).success).toBe(true);
    expect(skeletonSchema.safeParse(skeleton).success).toBe(true);
    expect(gmmSchema.safeParse(gmm).success).toBe(true);
    if (manifest.real_samples) expect(realSamplesSchema.safeParse(modelJson(manifest.real_samples.file)).success).toBe(true);
  });

  it('every GMM file decodes: intervals cover the action range the manifest states', async () => {
    const folder = await ModelFolder.open(new DirSource(MODEL_DIR));
    for (const d of manifest.decoders.filter((x) => !x.prior)) { // ACTOR has no GMMs (tests/web/actor.test.ts)
      for (const a of manifest.actions) {
        const g = await folder.gmm(d.id, a.name);
        expect([g.minLength, g.maxLength]).toEqual([a.min_length, a.max_length]);
        for (let L = a.min_length; L <= a.max_length; L++) expect(g.intervals.some((iv) => iv.start <= L && L <= iv.end)).toBe(true);
      }
    }
  });
});

describe('malformed manifests are rejected, naming the field', () => {
  const cases: [string, (m: Json) => void, RegExp][] = [
    ['unknown format_version', (m) => (m.format_version = 2), /format_version/],
    ['no actions', (m) => (m.actions = []), /actions/],
    ['max_length below min_length', (m) => (m.actions[0].max_length = m.actions[0].min_length - 1), /actions\.0\.max_length/],
    ['a non-integer length', (m) => (m.actions[0].min_length = 'short'), /actions\.0\.min_length/],
    ['a duplicate action', (m) => m.actions.push(m.actions[0]), /duplicate action/],
    ['output_dim not 3 + 6J', (m) => (m.decoders[0].output_dim += 1), /decoders\.0\.output_dim/],
    ['code_dim not fitting the composition', (m) => (m.decoders[0].code_dim += 1), /decoders\.0\.code_dim/],
    ['an action without a GMM', (m) => delete m.decoders[0].gmm[m.actions[0].name], /decoders\.0\.gmm\./],
    ['a malformed sha256', (m) => (m.skeleton.sha256 = 'xyz'), /skeleton\.sha256/],
    ['a path leaving the folder', (m) => (m.decoders[0].onnx.file = '../../etc/passwd'), /decoders\.0\.onnx\.file/],
    ['a missing skeleton entry', (m) => delete m.skeleton, /skeleton/],
    ['an unknown composition', (m) => (m.decoders[0].composition = 'multiply'), /decoders\.0\.composition/],
  ];
  for (const [name, edit, field] of cases) {
    it(name, () => {
      const m = copy(manifest);
      edit(m);
      rejects(manifestSchema, m, field);
    });
  }
});

describe('malformed GMM files are rejected', () => {
  const cases: [string, (g: Json) => void, RegExp][] = [
    ['weights not summing to 1', (g) => (g.intervals[0].components[0].weight += 0.25), /intervals\.0\.components: weights sum/],
    ['alpha_mean of the wrong size', (g) => g.alpha_mean.pop(), /alpha_mean/],
    ['an interval ending before it starts', (g) => (g.intervals[0].end = g.intervals[0].start - 1), /intervals\.0\.end/],
    ['an unknown dtype', (g) => (g.dtype = 'int8'), /dtype/],
    ['a mean that is not base64', (g) => (g.intervals[0].components[0].mean = 'not base64!'), /intervals\.0\.components\.0\.mean/],
    ['no components', (g) => (g.intervals[0].components = []), /intervals\.0\.components/],
  ];
  for (const [name, edit, field] of cases) {
    it(name, () => {
      const g = copy(gmm);
      edit(g);
      rejects(gmmSchema, g, field);
    });
  }

  it('a truncated covariance factor (valid base64, wrong length) names the component', () => {
    const g = copy(gmm);
    const key = g.covariance === 'diag' ? 'scale' : 'cholesky';
    g.intervals[0].components[0][key] = g.intervals[0].components[0][key].slice(0, 40);
    expect(() => decodeGmm(gmmSchema.parse(g), 'walk.json')).toThrow(new RegExp(`walk\\.json: intervals\\.0\\.components\\.0\\.${key}: expected \\d+ float`));
  });
});

describe('malformed format-3 GMM files are rejected, naming the field', () => {
  // Small files of tests/vectors/gmm_formats.json: length_full (float32, full), length_diag (float16, diag).
  const files = vectors<{ files: Record<string, Json> }>('gmm_formats.json').files;
  const lengthFull = files['length_full'];
  const lengthDiag = files['length_diag'];
  const intervalFile = files['full'];

  it('the format-3 vector files pass', () => {
    for (const g of [lengthFull, lengthDiag, intervalFile]) expect(gmmSchema.safeParse(g).success).toBe(true);
    expect(lengthFull.format_version).toBe(3);
  });

  const cases: [string, Json, (g: Json) => void, RegExp][] = [
    ['format 3 without conditioning', intervalFile, (g) => { g.format_version = 3; delete g.conditioning; }, /conditioning: is missing/],
    ['format 3 without covariance', lengthFull, (g) => delete g.covariance, /covariance: is missing/],
    ['an unknown format_version', lengthFull, (g) => (g.format_version = 4), /format_version/],
    ['an unknown conditioning', lengthFull, (g) => (g.conditioning = 'phase'), /conditioning/],
    ['a length file without length_standardisation', lengthFull, (g) => delete g.length_standardisation, /length_standardisation: is missing/],
    ['length_standardisation scale 0', lengthFull, (g) => (g.length_standardisation.scale = 0), /length_standardisation: must be/],
    ['length_standardisation scale < 0', lengthDiag, (g) => (g.length_standardisation.scale = -25), /length_standardisation: must be/],
    ['length_standardisation mean not a number', lengthFull, (g) => (g.length_standardisation.mean = '70'), /length_standardisation\.mean/],
    ['two intervals in a length file', lengthFull, (g) => g.intervals.push(structuredClone(g.intervals[0])), /intervals: has 2 entries/],
    ['a missing length_mean', lengthFull, (g) => delete g.intervals[0].components[1].length_mean, /intervals\.0\.components\.1\.length_mean: is missing/],
    ['a missing length_scale', lengthDiag, (g) => delete g.intervals[0].components[0].length_scale, /intervals\.0\.components\.0\.length_scale: is missing/],
    ['length_scale 0', lengthFull, (g) => (g.intervals[0].components[2].length_scale = 0), /intervals\.0\.components\.2\.length_scale: must be a finite number > 0/],
    ['length_scale < 0', lengthDiag, (g) => (g.intervals[0].components[1].length_scale = -0.8), /intervals\.0\.components\.1\.length_scale: must be a finite number > 0/],
    ['a missing slope in a full length file', lengthFull, (g) => delete g.intervals[0].components[0].slope, /intervals\.0\.components\.0\.slope: is missing/],
    ['a slope that is not base64', lengthFull, (g) => (g.intervals[0].components[0].slope = 'not base64!'), /intervals\.0\.components\.0\.slope/],
  ];
  for (const [name, base, edit, field] of cases) {
    it(name, () => {
      const g = copy(base);
      edit(g);
      rejects(gmmSchema, g, field);
    });
  }

  it('a diagonal length file needs no slope; an interval file needs no length fields', () => {
    const noSlope = copy(lengthDiag); // gmm_formats.json's diagonal length file carries slopes: strip them
    for (const c of noSlope.intervals[0].components) delete c.slope;
    expect(gmmSchema.safeParse(noSlope).success).toBe(true);
    const g = copy(intervalFile);
    g.format_version = 3;
    g.conditioning = 'intervals';
    expect(gmmSchema.safeParse(g).success).toBe(true);
  });

  // Valid base64 of the wrong size or holding NaN/Inf: decodeGmm names the file and field.
  const f32 = (values: number[]) => Buffer.from(new Float32Array(values).buffer).toString('base64');
  const withHalf = (b64: string, index: number, bits: number) => {
    const b = Buffer.from(b64, 'base64');
    b.writeUInt16LE(bits, index * 2);
    return b.toString('base64');
  };
  const decodeCases: [string, Json, (g: Json) => void, RegExp][] = [
    ['a slope of the wrong size', lengthFull, (g) => (g.intervals[0].components[1].slope = f32([1, 2, 3, 4, 5])), /walk\.json: intervals\.0\.components\.1\.slope: expected 6 float32 values/],
    ['a slope with a NaN', lengthFull, (g) => (g.intervals[0].components[0].slope = f32([0, 0, NaN, 0, 0, 0])), /walk\.json: intervals\.0\.components\.0\.slope: value 2 is NaN/],
    ['a NaN decoded from a float16 mean', lengthDiag, (g) => (g.intervals[0].components[1].mean = withHalf(g.intervals[0].components[1].mean, 3, 0x7e00)), /walk\.json: intervals\.0\.components\.1\.mean: value 3 is NaN/],
    ['an Infinity decoded from a float16 scale', lengthDiag, (g) => (g.intervals[0].components[0].scale = withHalf(g.intervals[0].components[0].scale, 0, 0x7c00)), /walk\.json: intervals\.0\.components\.0\.scale: value 0 is Infinity/],
    ['a -Infinity in a float32 cholesky', intervalFile, (g) => {
      const b = Buffer.from(g.intervals[1].components[0].cholesky, 'base64');
      b.writeFloatLE(-Infinity, 4);
      g.intervals[1].components[0].cholesky = b.toString('base64');
    }, /walk\.json: intervals\.1\.components\.0\.cholesky: value 1 is -Infinity/],
  ];
  for (const [name, base, edit, message] of decodeCases) {
    it(name, () => {
      const g = copy(base);
      edit(g);
      const parsed = gmmSchema.parse(g);
      expect(() => decodeGmm(parsed, 'walk.json')).toThrow(ArtifactError);
      expect(() => decodeGmm(parsed, 'walk.json')).toThrow(message);
    });
  }
});

describe('malformed skeletons are rejected', () => {
  const cases: [string, (s: Json) => void, RegExp][] = [
    ['a parent after its child', (s) => (s.parents[1] = s.parents.length - 1), /parents\.1/],
    ['offsets of the wrong count', (s) => s.offsets.pop(), /offsets/],
    ['an offset that is not xyz', (s) => (s.offsets[1] = [0, 1]), /offsets\.1/],
    ['an end site on a missing joint', (s) => (s.end_sites = [{ name: 'head', parent: 99, offset: [0, 0, 0] }]), /end_sites\.0\.parent/],
  ];
  for (const [name, edit, field] of cases) {
    it(name, () => {
      const s = copy(skeleton);
      edit(s);
      rejects(skeletonSchema, s, field);
    });
  }
});

describe('the loader names the file that is missing, truncated, altered or not JSON', () => {
  const real = (rel: string) => new Uint8Array(readFileSync(join(MODEL_DIR, rel)));
  const open = (overrides: Record<string, Uint8Array>) => ModelFolder.open(new DirSource(MODEL_DIR, overrides));

  it('opens the real folder', async () => {
    const f = await open({});
    expect(f.skeleton.numJoints).toBe(manifest.decoders[0]!.num_joints);
  });
  it('manifest not JSON', async () => {
    await expect(open({ 'manifest.json': new TextEncoder().encode('{"format_version": 1,') })).rejects.toThrow(/manifest\.json: is not valid JSON/);
  });
  it('skeleton truncated', async () => {
    await expect(open({ [manifest.skeleton.file]: real(manifest.skeleton.file).slice(0, 100) })).rejects.toThrow(/skeleton\.json: has 100 bytes, the manifest says/);
  });
  it('skeleton altered (same size)', async () => {
    const b = real(manifest.skeleton.file);
    b[b.length - 3] = b[b.length - 3] === 0x20 ? 0x0a : 0x20;
    await expect(open({ [manifest.skeleton.file]: b })).rejects.toThrow(/skeleton\.json: checksum mismatch/);
  });
  it('GMM altered: only that action fails, another still loads', async () => {
    const d = manifest.decoders[0]!;
    const [a0, a1] = manifest.actions;
    const b = real(d.gmm[a0!.name]!.file);
    b[Math.floor(b.length / 2)] = b[Math.floor(b.length / 2)]! ^ 1;
    const f = await open({ [d.gmm[a0!.name]!.file]: b });
    await expect(f.gmm(d.id, a0!.name)).rejects.toThrow(new RegExp(`${d.gmm[a0!.name]!.file.replace(/[/.]/g, '\\$&')}: checksum mismatch`));
    if (a1) await expect(f.gmm(d.id, a1.name)).resolves.toMatchObject({ action: a1.name });
  });
  it('ONNX missing', async () => {
    const f = await ModelFolder.open(new DirSource(join(MODEL_DIR, 'nowhere'), { 'manifest.json': real('manifest.json'), [manifest.skeleton.file]: real(manifest.skeleton.file) }));
    await expect(f.onnxBytes(manifest.decoders[0]!.id)).rejects.toThrow(/decoder\.onnx: is missing/);
  });
});
