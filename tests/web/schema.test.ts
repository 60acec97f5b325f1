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
import { DirSource, MODEL_DIR, modelJson } from './helpers';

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
    for (const d of manifest.decoders) {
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
