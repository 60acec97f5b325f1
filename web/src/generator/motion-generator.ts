/**
 * The one door the UI uses: generate({action, length, seed, decoder}) → joint positions ready to play.
 * Behind it: the action's GMM (loaded on first use) → code → the decoder's ORT session (created once,
 * warmed up) → 6D → FK. The UI never sees GMMs, sessions or tensors.
 */
import { DecoderSession } from '../decoder/session';
import type { OrtModule } from '../decoder/session';
import type { Decoder, DecoderFactory } from '../decoder/worker-decoder';
import { approximateEndSites } from '../kinematics/end-sites';
import { forwardKinematics } from '../kinematics/fk';
import { repairUnreliableSixd } from '../kinematics/sixd-repair';
import type { ModelFolder } from '../manifest/model-folder';
import { MAX_COORD_M } from '../manifest/schema';
import { sampleActorCode } from '../sampler/actor-prior';
import { blendCodes } from '../sampler/blend';
import { sampleCode } from '../sampler/sample';
import type { CodeSample } from '../sampler/sample';
import { steerSample } from './code-steer';
import type { CodeSteer } from './code-steer';

export interface GenerateRequest {
  action: string;
  length: number;
  seed: number;
  decoder: string;
  /** A code other than the plain draw (latent-map point, training sequence, blend): generator/code-steer.ts. */
  steer?: CodeSteer;
}

export interface Motion {
  frames: number;
  fps: number;
  /** [T, J, 3] metres, Y up */
  joints: Float32Array;
  /** [T, E, 3] end sites (head, toes) */
  endSites: Float32Array;
}

export interface GeneratedMotion extends Motion {
  request: GenerateRequest;
  /** [T, 3 + 6J] the decoder's output (root + local 6D), what the BVH / glTF downloads export. */
  motion: Float32Array;
  /** True when the requested length was outside the trained range and was clamped. */
  clamped: boolean;
  interval: number;
  component: number;
  /** The sequence code β that was decoded (binary64, before the float32 code). */
  beta: Float64Array;
  sampleMs: number;
  inferenceMs: number;
  totalMs: number;
}

/**
 * A motion that came out NaN, ±Inf or absurdly far away (a broken decoder or GMM that passed every file check):
 * the app tells it as a notice naming the request and draws nothing, instead of animating an invisible figure.
 */
export class ImpossibleMotionError extends Error {
  constructor(
    readonly request: GenerateRequest,
    decoderLabel: string,
    what: string,
  ) {
    super(`${request.action}, ${request.length} frames, seed ${request.seed}, ${decoderLabel} decoder: ${what} holds non-finite or impossible values, so nothing is drawn. Re-export the model folder.`);
    this.name = 'ImpossibleMotionError';
  }
}

/** True when every value is finite and within ±limit. */
function allWithin(values: ArrayLike<number>, limit: number): boolean {
  for (let i = 0; i < values.length; i++) if (!(Math.abs(values[i]!) <= limit)) return false;
  return true;
}

export class MotionGenerator {
  private readonly sessions = new Map<string, Promise<Decoder>>();

  /**
   * `decoders`: onnxruntime-web on this thread (it may still be loading; only sessions wait for it), or a factory
   * of decoders that run elsewhere (the app's decoder worker, decoder/worker-decoder.ts).
   */
  constructor(
    readonly model: ModelFolder,
    private readonly decoders: OrtModule | Promise<OrtModule> | DecoderFactory,
  ) {}

  /** Creates (once) and warms up a decoder's session; later calls share it. A failed one is retried. */
  prepare(decoderId: string): Promise<Decoder> {
    let p = this.sessions.get(decoderId);
    if (!p) {
      const info = this.model.decoder(decoderId);
      const d = this.decoders;
      const make: DecoderFactory = typeof d === 'function' ? d : (bytes, shape, file) => Promise.resolve(d).then((ort) => DecoderSession.create(ort, bytes, shape, file));
      p = this.model.onnxBytes(decoderId).then((bytes) => make(bytes, { codeDim: info.code_dim, outputDim: info.output_dim }, this.model.describe(info.onnx)));
      void p.then(() => performance.mark(`inr:session-${decoderId}`), () => undefined);
      p.catch(() => this.sessions.delete(decoderId));
      this.sessions.set(decoderId, p);
    }
    return p;
  }

  /** Starts loading what these requests need, all at once (the gallery needs every action's GMM). */
  prefetch(requests: GenerateRequest[]): void {
    for (const r of requests) {
      if (this.model.decoder(r.decoder).prior) this.model.actorBias(r.decoder, r.action).catch(() => undefined);
      else this.model.gmm(r.decoder, r.action).catch(() => undefined); // reported by generate()
      this.prepare(r.decoder).catch(() => undefined);
    }
  }

  /**
   * The request's code: from the action's GMM (docs/sampling.md §4), or for ACTOR from its prior N(0, I) + the
   * action's bias (§6), at any length (no trained range, no interval or component: both are -1).
   */
  private async sample(request: GenerateRequest): Promise<{ sample: CodeSample; sampleMs: number }> {
    if (this.model.decoder(request.decoder).prior) {
      const bias = await this.model.actorBias(request.decoder, request.action);
      const s0 = performance.now();
      const { epsilon, code: drawn } = sampleActorCode(bias, request.seed);
      // A blend of two seeds' codes (docs/sampling.md §8); map steers need training codes, which ACTOR has none of.
      const steer = request.steer;
      const code = steer?.kind === 'blend' ? Float32Array.from(blendCodes(drawn, sampleActorCode(bias, steer.seedB).code, steer.t, steer.mode)) : drawn;
      const length = Math.max(1, Math.round(request.length));
      const sample: CodeSample = { length, clamped: false, interval: -1, component: -1, u: 0, weights: new Float64Array(0), epsilon, beta: Float64Array.from(code), code };
      return { sample, sampleMs: performance.now() - s0 };
    }
    const gmm = await this.model.gmm(request.decoder, request.action);
    const s0 = performance.now();
    let sample = sampleCode(gmm, request.length, request.seed);
    if (request.steer) sample = await steerSample(this.model, request.decoder, request.action, sample, request.steer);
    return { sample, sampleMs: performance.now() - s0 };
  }

  async generate(request: GenerateRequest): Promise<GeneratedMotion> {
    const t0 = performance.now();
    const [{ sample, sampleMs }, session] = await Promise.all([this.sample(request), this.prepare(request.decoder)]);
    const used = { ...request, length: sample.length };
    const impossible = (what: string) => new ImpossibleMotionError(used, this.model.decoder(request.decoder).label, what);
    if (!allWithin(sample.code, Infinity) || !allWithin(sample.weights, 1)) throw impossible('the sampled code');
    const decoded = await session.decode(sample.code, sample.length);
    if (!allWithin(decoded.motion, Infinity)) throw impossible('the decoded motion');
    const { inferenceMs } = decoded;
    // Unreliable 6D frames (columns shrunk towards zero) would flip the body between two frames.
    const motion = repairUnreliableSixd(decoded.motion, sample.length, this.model.skeleton.numJoints);
    const poses = forwardKinematics(this.model.skeleton, motion, sample.length);
    if (!allWithin(poses.joints, MAX_COORD_M) || !allWithin(poses.endSites, MAX_COORD_M)) throw impossible('the posed skeleton');
    return {
      request: used,
      clamped: sample.clamped,
      interval: sample.interval,
      component: sample.component,
      beta: sample.beta,
      motion,
      frames: poses.frames,
      fps: this.model.fps,
      joints: poses.joints,
      endSites: poses.endSites,
      sampleMs,
      inferenceMs,
      totalMs: performance.now() - t0,
    };
  }

  /** The shipped real sequence of `action` whose length is nearest to `length`, or null. */
  async realMotion(action: string, length: number): Promise<(Motion & { source: string }) | null> {
    const samples = (await this.model.realSamples()).filter((s) => s.action === action);
    if (samples.length === 0) return null;
    const best = samples.reduce((a, b) => (Math.abs(b.length - length) < Math.abs(a.length - length) ? b : a));
    const endSites = approximateEndSites(this.model.skeleton, best.joints, best.length);
    return { frames: best.length, fps: best.fps, joints: best.joints, endSites, source: best.source };
  }
}
