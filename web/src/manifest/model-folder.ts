/**
 * One exported model folder (docs/artifacts.md): the manifest and skeleton up front, every other file on
 * first use, each checked against the manifest's size and sha256 and its schema before anyone sees it.
 */
import type { z } from 'zod';
import { decodeField } from './binary';
import { ArtifactError, describeIssues } from './errors';
import { MAX_COORD_M, actorPriorSchema, gmmSchema, latentMapSchema, manifestSchema, realSamplesSchema, skeletonSchema } from './schema';
import type { DecoderInfo, FileRef, Manifest } from './schema';
import type { FileSource } from './source';
import { sha256Hex } from './sha256';
import { decodeGmm } from '../sampler/gmm';
import type { ActionGmm } from '../sampler/gmm';
import { decodeLatentMap } from '../sampler/latent-map';
import type { ActionMap } from '../sampler/latent-map';
import { buildSkeleton } from '../kinematics/skeleton';
import type { Skeleton } from '../kinematics/skeleton';

export interface RealSample {
  action: string;
  length: number;
  source: string;
  fps: number;
  /** [T, J, 3] */
  joints: Float32Array;
}

export function parseJson<S extends z.ZodType>(bytes: Uint8Array, schema: S, name: string): z.infer<S> {
  let data: unknown;
  try {
    data = JSON.parse(new TextDecoder().decode(bytes));
  } catch (err) {
    throw new ArtifactError(name, `is not valid JSON (${(err as Error).message})`);
  }
  const parsed = schema.safeParse(data);
  if (!parsed.success) throw new ArtifactError(name, `does not match its schema: ${describeIssues(parsed.error.issues)}`);
  return parsed.data;
}

export class ModelFolder {
  private readonly gmms = new Map<string, Promise<ActionGmm>>();
  private readonly priors = new Map<string, Promise<Map<string, Float32Array>>>();
  private real: Promise<RealSample[]> | null = null;
  private readonly maps = new Map<string, Promise<Map<string, ActionMap>>>();

  private constructor(
    readonly source: FileSource,
    readonly manifest: Manifest,
    readonly skeleton: Skeleton,
  ) {}

  static async open(source: FileSource): Promise<ModelFolder> {
    const manifest = parseJson(await source.read('manifest.json'), manifestSchema, source.describe('manifest.json'));
    const skelFile = parseJson(await readVerified(source, manifest.skeleton), skeletonSchema, source.describe(manifest.skeleton.file));
    const skeleton = buildSkeleton(skelFile);
    for (const d of manifest.decoders) {
      if (d.num_joints !== skeleton.numJoints) {
        throw new ArtifactError(source.describe('manifest.json'), `decoders.${d.id}.num_joints is ${d.num_joints} but skeleton.json has ${skeleton.numJoints} joints`);
      }
    }
    return new ModelFolder(source, manifest, skeleton);
  }

  get fps(): number {
    return this.manifest.dataset.fps;
  }

  decoder(id: string): DecoderInfo {
    const d = this.manifest.decoders.find((x) => x.id === id);
    if (!d) throw new RangeError(`no decoder "${id}" in the manifest`);
    return d;
  }

  describe(ref: FileRef): string {
    return this.source.describe(ref.file);
  }

  /** The decoder's ONNX bytes, verified. */
  onnxBytes(decoderId: string): Promise<Uint8Array> {
    return readVerified(this.source, this.decoder(decoderId).onnx);
  }

  /** The action's GMM for one decoder, loaded and decoded once (a failed load is retried next time). */
  gmm(decoderId: string, action: string): Promise<ActionGmm> {
    const key = `${decoderId}/${action}`;
    let p = this.gmms.get(key);
    if (!p) {
      p = this.loadGmm(decoderId, action);
      p.catch(() => this.gmms.delete(key));
      this.gmms.set(key, p);
    }
    return p;
  }

  private async loadGmm(decoderId: string, action: string): Promise<ActionGmm> {
    const d = this.decoder(decoderId);
    const ref = d.gmm[action];
    if (!ref) throw new ArtifactError(this.source.describe('manifest.json'), `decoder "${decoderId}" lists no GMM for action "${action}"`);
    const name = this.describe(ref);
    const file = parseJson(await readVerified(this.source, ref), gmmSchema, name);
    if (file.action !== action) throw new ArtifactError(name, `is the GMM of action "${file.action}", the manifest says "${action}"`);
    if (file.beta_dim !== d.beta_dim || file.alpha_dim !== d.alpha_dim || file.composition !== d.composition) {
      throw new ArtifactError(name, `beta_dim/alpha_dim/composition (${file.beta_dim}/${file.alpha_dim}/${file.composition}) differ from decoder "${decoderId}" in the manifest (${d.beta_dim}/${d.alpha_dim}/${d.composition})`);
    }
    return decodeGmm(file, name);
  }

  /** An ACTOR decoder's bias for one action (docs/sampling.md §6); the prior file is loaded and checked once. */
  async actorBias(decoderId: string, action: string): Promise<Float32Array> {
    let p = this.priors.get(decoderId);
    if (!p) {
      p = this.loadPrior(decoderId);
      p.catch(() => this.priors.delete(decoderId));
      this.priors.set(decoderId, p);
    }
    const bias = (await p).get(action);
    if (!bias) throw new ArtifactError(this.describe(this.decoder(decoderId).prior!), `has no bias for action "${action}"`);
    return bias;
  }

  private async loadPrior(decoderId: string): Promise<Map<string, Float32Array>> {
    const d = this.decoder(decoderId);
    if (!d.prior) throw new ArtifactError(this.source.describe('manifest.json'), `decoder "${decoderId}" has no prior`);
    const name = this.describe(d.prior);
    const file = parseJson(await readVerified(this.source, d.prior), actorPriorSchema, name);
    if (file.dim !== d.code_dim) throw new ArtifactError(name, `dim is ${file.dim}, decoder "${decoderId}" has code_dim ${d.code_dim}`);
    return new Map(Object.entries(file.bias).map(([a, b]) => [a, Float32Array.from(b)]));
  }

  /**
   * The decoder's latent map (docs/sampling.md §7), loaded and checked once; null when the folder lists none
   * (exported before maps, or an ACTOR decoder) — the map then says it is not available for this folder.
   */
  async latentMap(decoderId: string): Promise<Map<string, ActionMap> | null> {
    const d = this.decoder(decoderId);
    const ref = d.latent_map;
    if (!ref) return null;
    let p = this.maps.get(decoderId);
    if (!p) {
      const name = this.describe(ref);
      p = readVerified(this.source, ref).then((bytes) => decodeLatentMap(parseJson(bytes, latentMapSchema, name), name, d.beta_dim));
      p.catch(() => this.maps.delete(decoderId));
      this.maps.set(decoderId, p);
    }
    return p;
  }

  /** The shipped real training sequences ([] when the folder has none). */
  realSamples(): Promise<RealSample[]> {
    const ref = this.manifest.real_samples;
    if (!ref) return Promise.resolve([]);
    if (!this.real) {
      this.real = (async () => {
        const name = this.describe(ref);
        const file = parseJson(await readVerified(this.source, ref), realSamplesSchema, name);
        const J = this.skeleton.numJoints;
        if (file.num_joints !== undefined && file.num_joints !== J) {
          throw new ArtifactError(name, `num_joints is ${file.num_joints} but skeleton.json has ${J} joints`);
        }
        return file.samples.map((s, i) => {
          const values = decodeField(name, `samples.${i}.joints`, s.joints, file.dtype, s.length * J * 3, `${s.length}×${J}×3`, MAX_COORD_M);
          return { action: s.action, length: s.length, source: s.source, fps: file.fps, joints: Float32Array.from(values) };
        });
      })();
      this.real.catch(() => (this.real = null));
    }
    return this.real;
  }
}

/** Reads a file listed in the manifest and checks its size and sha256. */
export async function readVerified(source: FileSource, ref: FileRef): Promise<Uint8Array> {
  const bytes = await source.read(ref.file);
  const name = source.describe(ref.file);
  if (bytes.length !== ref.bytes) {
    throw new ArtifactError(name, `has ${bytes.length} bytes, the manifest says ${ref.bytes} (truncated or replaced)`);
  }
  const digest = await sha256Hex(bytes);
  if (digest !== ref.sha256) {
    throw new ArtifactError(name, `checksum mismatch: sha256 is ${digest.slice(0, 12)}…, the manifest says ${ref.sha256.slice(0, 12)}…`);
  }
  return bytes;
}
