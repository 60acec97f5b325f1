// The latent map's maths (docs/sampling.md §7–8) on the shipped maps: the PCA plane, the lift of a map point,
// the evaluation's code plausibility reproduced from the TS sampler, component ellipses, lerp/slerp.
import { beforeAll, describe, expect, it } from 'vitest';
import { actionMap, MapUnavailableError, placeCode } from '../../web/src/generator/code-steer';
import { ArtifactError } from '../../web/src/manifest/errors';
import { ModelFolder } from '../../web/src/manifest/model-folder';
import { latentMapSchema } from '../../web/src/manifest/schema';
import { blendCodes, lerpCodes, slerpCodes } from '../../web/src/sampler/blend';
import type { ActionGmm } from '../../web/src/sampler/gmm';
import { decodeLatentMap, liftPoint, nearestCodeDistance, plausibilityRatio, project, projectComponents, sequenceCode } from '../../web/src/sampler/latent-map';
import type { ActionMap } from '../../web/src/sampler/latent-map';
import { sampleCode } from '../../web/src/sampler/sample';
import { DirSource, MODEL_DIR, modelJson } from './helpers';

let model: ModelFolder;
const maps = new Map<string, Map<string, ActionMap>>();
beforeAll(async () => {
  model = await ModelFolder.open(new DirSource(MODEL_DIR));
  for (const d of model.manifest.decoders) {
    const m = await model.latentMap(d.id);
    if (m) maps.set(d.id, m);
  }
});

const median = (xs: number[]) => {
  const s = [...xs].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2]! : (s[n / 2 - 1]! + s[n / 2]!) / 2;
};

describe('the shipped latent maps', () => {
  it('every INR decoder ships one with every action; ACTOR has none', () => {
    for (const d of model.manifest.decoders) {
      if (d.prior) expect(maps.has(d.id)).toBe(false);
      else expect([...maps.get(d.id)!.keys()].sort()).toEqual(model.manifest.actions.map((a) => a.name).sort());
    }
  });

  it('the points are the principal components: variance along each axis = explained × total, uncorrelated', () => {
    for (const [, m] of maps) {
      for (const [, a] of m) {
        const N = a.lengths.length, D = a.dim;
        let total = 0;
        for (let i = 0; i < D; i++) {
          let mu = 0;
          for (let n = 0; n < N; n++) mu += a.codes[n * D + i]!;
          mu /= N;
          for (let n = 0; n < N; n++) total += (a.codes[n * D + i]! - mu) ** 2;
        }
        let xx = 0, yy = 0, xy = 0, mx = 0, my = 0;
        for (let n = 0; n < N; n++) { mx += a.points[2 * n]!; my += a.points[2 * n + 1]!; }
        expect(Math.abs(mx / N)).toBeLessThan(1e-9); // centred on the codes' mean
        expect(Math.abs(my / N)).toBeLessThan(1e-9);
        for (let n = 0; n < N; n++) { const x = a.points[2 * n]!, y = a.points[2 * n + 1]!; xx += x * x; yy += y * y; xy += x * y; }
        expect(xx / total).toBeCloseTo(a.explained[0], 9);
        expect(yy / total).toBeCloseTo(a.explained[1], 9);
        expect(xx).toBeGreaterThanOrEqual(yy);
        expect(Math.abs(xy) / Math.sqrt(xx * yy)).toBeLessThan(1e-9);
      }
    }
  });

  it('code plausibility: the TS sampler and nearest-code distance reproduce the reference Python measured', async () => {
    for (const [decoder, m] of maps) {
      for (const name of ['walk', 'jump', 'spinkick']) {
        const a = m.get(name)!;
        const gmm = await model.gmm(decoder, name);
        const trained = [...new Set(a.lengths)].filter((n) => n >= gmm.minLength && n <= gmm.maxLength);
        const dists = trained.flatMap((n) => Array.from({ length: 12 }, (_, s) => nearestCodeDistance(a, sampleCode(gmm, n, s).beta)));
        expect(median(dists) / a.reference).toBeCloseTo(1, 9);
        expect(plausibilityRatio(a, sequenceCode(a, 0))).toBe(0); // a training code is its own nearest
      }
    }
  });

  it('a map point lifts to a code on that point, keeping the draw off the plane', async () => {
    const a = maps.get('mlp')!.get('walk')!;
    const gmm = await model.gmm('mlp', 'walk');
    const drawn = sampleCode(gmm, 60, 7).beta;
    for (const p of [[0, 0], [3.25, -1.5], [-12, 8]] as [number, number][]) {
      const beta = liftPoint(a, p, drawn);
      const [x, y] = project(a, beta);
      expect(Math.abs(x - p[0])).toBeLessThan(1e-9);
      expect(Math.abs(y - p[1])).toBeLessThan(1e-9);
      // β − β_s lies in the plane: removing its projection leaves nothing.
      const diff = beta.map((v, i) => v - drawn[i]!);
      const [dx, dy] = [project(a, diff.map((v, i) => v + a.mean[i]!))[0], project(a, diff.map((v, i) => v + a.mean[i]!))[1]];
      const rest = diff.map((v, i) => v - dx * a.axes[i]! - dy * a.axes[a.dim + i]!);
      expect(Math.max(...rest.map(Math.abs))).toBeLessThan(1e-9);
    }
    // The draw's own point gives the draw back (to rounding).
    const own = liftPoint(a, project(a, drawn), drawn);
    expect(Math.max(...own.map((v, i) => Math.abs(v - drawn[i]!)))).toBeLessThan(1e-12);
  });

  it('component ellipses: P L Lᵀ Pᵀ of a packed full factor equals the dense product', () => {
    const a = maps.get('mlp')!.get('walk')!;
    const D = a.dim;
    let seed = 1;
    const rnd = () => ((seed = (seed * 16807) % 2147483647) / 2147483647) - 0.5;
    const packed = new Float64Array((D * (D + 1)) / 2).map(rnd);
    const mean = Float64Array.from(a.mean, (v) => v + rnd());
    const gmm: ActionGmm = { action: 'walk', composition: 'concat', betaDim: D, alphaDim: 1, alphaMean: new Float64Array(1), conditioning: 'intervals', minLength: 1, maxLength: 9,
      intervals: [{ start: 1, end: 9, components: [{ weight: 1, mean, factor: { kind: 'full', packed }, lengthMean: NaN, lengthScale: NaN, slope: null }] }] };
    const [c] = projectComponents(a, gmm, 5);
    const L = (i: number, j: number) => (j <= i ? packed[(i * (i + 1)) / 2 + j]! : 0);
    const want = [0, 0, 0];
    for (let i = 0; i < D; i++) for (let j = 0; j < D; j++) {
      let s = 0; // Σ_ij = Σ_k L_ik L_jk
      for (let k = 0; k <= Math.min(i, j); k++) s += L(i, k) * L(j, k);
      want[0]! += a.axes[i]! * s * a.axes[j]!;
      want[1]! += a.axes[i]! * s * a.axes[D + j]!;
      want[2]! += a.axes[D + i]! * s * a.axes[D + j]!;
    }
    c!.cov.forEach((v, k) => expect(v).toBeCloseTo(want[k]!, 9));
    expect(c!.centre).toEqual(project(a, mean));
    expect(c!.weight).toBe(1);
  });
});

describe('blending two codes', () => {
  const a = Float64Array.from({ length: 128 }, (_, i) => Math.sin(i * 1.7) * 1.3);
  const b = Float64Array.from({ length: 128 }, (_, i) => Math.cos(i * 0.9) * 0.7 + 0.1);
  it('t = 0 and t = 1 give a and b bit for bit, both modes', () => {
    for (const mode of ['linear', 'spherical'] as const) {
      expect(Array.from(blendCodes(a, b, 0, mode))).toEqual(Array.from(a));
      expect(Array.from(blendCodes(a, b, 1, mode))).toEqual(Array.from(b));
    }
  });
  it('slerp keeps the norm of equal-norm codes and halves the angle at t = 0.5; lerp shrinks it', () => {
    const nb = Math.hypot(...b), na = Math.hypot(...a);
    const b2 = b.map((v) => (v * na) / nb);
    const mid = slerpCodes(a, b2, 0.5), lin = lerpCodes(a, b2, 0.5);
    expect(Math.hypot(...mid)).toBeCloseTo(na, 9);
    expect(Math.hypot(...lin)).toBeLessThan(na * 0.99);
    const angle = (x: Float64Array, y: Float64Array) => Math.acos(x.reduce((s, v, i) => s + v * y[i]!, 0) / (Math.hypot(...x) * Math.hypot(...y)));
    expect(angle(a, mid)).toBeCloseTo(angle(a, b2) / 2, 9);
  });
  it('nearly parallel codes fall back to the linear blend; t outside [0, 1] is refused', () => {
    const a2 = a.map((v) => v * 2);
    expect(Array.from(slerpCodes(a, a2, 0.3))).toEqual(Array.from(lerpCodes(a, a2, 0.3)));
    expect(() => blendCodes(a, b, 1.5, 'linear')).toThrow(/\[0, 1\]/);
  });
});

describe('bad latent map files', () => {
  const file = modelJson<Record<string, unknown>>('mlp/latent_map.json');
  it('a count that does not match its lists is named', () => {
    const bad = structuredClone(file) as { actions: Record<string, { lengths: number[] }> };
    bad.actions['walk']!.lengths.pop();
    const r = latentMapSchema.safeParse(bad);
    expect(r.success).toBe(false);
    expect(JSON.stringify(r.error!.issues)).toMatch(/lengths/);
  });
  it('axes that are not orthonormal, or the wrong beta_dim, are ArtifactErrors naming the file', () => {
    const parsed = latentMapSchema.parse(file);
    expect(() => decodeLatentMap(parsed, 'x/latent_map.json', 64)).toThrow(ArtifactError);
    const walk = parsed.actions['walk']!;
    const axes = Buffer.from(walk.axes, 'base64');
    new DataView(axes.buffer, axes.byteOffset).setFloat64(0, 5, true);
    const broken = { ...parsed, actions: { walk: { ...walk, axes: axes.toString('base64') } } };
    expect(() => decodeLatentMap(broken, 'x/latent_map.json', 128)).toThrow(/x\/latent_map\.json.*not orthonormal/);
  });
});

describe('folders and the map', () => {
  it('a flipped byte in latent_map.json is a checksum error naming the file', async () => {
    const ref = model.manifest.decoders.find((d) => d.latent_map)!.latent_map!;
    const bytes = new Uint8Array(await new DirSource(MODEL_DIR).read(ref.file));
    bytes[100] = bytes[100]! ^ 1;
    const f = await ModelFolder.open(new DirSource(MODEL_DIR, { [ref.file]: bytes }));
    const err = await f.latentMap('mlp').catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ArtifactError);
    expect((err as ArtifactError).file).toMatch(/mlp\/latent_map\.json$/);
    expect(String((err as ArtifactError).problem ?? (err as Error).message)).toMatch(/checksum mismatch/);
  });

  it('a folder exported before maps: no map, and the reason says so', async () => {
    const manifest = modelJson<{ decoders: Record<string, unknown>[] }>('manifest.json');
    for (const d of manifest.decoders) delete d['latent_map'];
    const f = await ModelFolder.open(new DirSource(MODEL_DIR, { 'manifest.json': new TextEncoder().encode(JSON.stringify(manifest)) }));
    expect(await f.latentMap('mlp')).toBeNull();
    await expect(actionMap(f, 'mlp', 'walk')).rejects.toThrow(MapUnavailableError);
    await expect(actionMap(f, 'mlp', 'walk')).rejects.toThrow(/exported before maps.*Re-export/);
    await expect(actionMap(model, 'actor', 'walk')).rejects.toThrow(/no training sequence codes/);
    expect(await placeCode(f, 'mlp', 'walk', new Float64Array(128))).toBeNull();
  });
});

describe('blends through the generator (onnxruntime-web)', () => {
  it('t = 0 / 1 decode A / B bit for bit for an INR decoder and for ACTOR; t = 0.5 differs from both', async () => {
    const ortMod = await import('onnxruntime-web');
    ortMod.env.wasm.numThreads = 1;
    const { MotionGenerator } = await import('../../web/src/generator/motion-generator');
    const gen = new MotionGenerator(model, ortMod as never);
    for (const decoder of ['mlp', 'actor']) {
      const r = { action: 'jump', length: 40, seed: 5, decoder };
      const a = await gen.generate(r), b = await gen.generate({ ...r, seed: 9 });
      for (const mode of ['linear', 'spherical'] as const) {
        const at = async (t: number) => (await gen.generate({ ...r, steer: { kind: 'blend', seedB: 9, t, mode } })).motion;
        expect(Array.from(await at(0))).toEqual(Array.from(a.motion));
        expect(Array.from(await at(1))).toEqual(Array.from(b.motion));
        const mid = await at(0.5);
        expect(Array.from(mid)).not.toEqual(Array.from(a.motion));
        expect(Array.from(mid)).not.toEqual(Array.from(b.motion));
      }
    }
  });
});
