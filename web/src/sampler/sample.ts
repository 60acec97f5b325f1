/**
 * Drawing one motion code for (action, length, seed): docs/sampling.md §4 (interval files) and §4b
 * (length-conditional files), in their order of draws and of binary64 operations.
 */
import type { ActionGmm, GmmComponent } from './gmm';
import { pickInterval } from './gmm';
import { Xoshiro128 } from './prng';

export interface CodeSample {
  /** The length actually used (clamped to the trained range). */
  length: number;
  clamped: boolean;
  interval: number;
  component: number;
  /** The component draw and the standard normals, kept so a mismatch with Python can be located. */
  u: number;
  /** The component weights u was walked over: the file's, or π conditional on the length (§4b). */
  weights: Float64Array;
  epsilon: Float64Array;
  beta: Float64Array;
  /** The composed code, as the decoder's float32 input. */
  code: Float32Array;
}

/**
 * §4b step 4's bound on d = ℓ − μ_ℓk in units of σ_ℓk: √3 (the same binary64 as Python's EXTRAPOLATION_BOUND).
 * Past a component's own lengths its slope is an extrapolation; unbounded, it drew codes far from the data.
 */
export const EXTRAPOLATION_BOUND = 1.7320508075688772;

/** The one rule for a requested length in both samplers (docs/sampling.md §4.1): ⌊L + 0.5⌋, a half rounds up. */
export function roundLength(length: number): number {
  if (!Number.isFinite(length)) throw new RangeError(`length ${length} is not a finite number of frames`);
  return Math.floor(length + 0.5);
}

export function clampLength(gmm: ActionGmm, length: number): number {
  return Math.min(gmm.maxLength, Math.max(gmm.minLength, roundLength(length)));
}

/** §4b step 4: d = ℓ − μ_ℓk clamped to [−c·σ_ℓk, c·σ_ℓk] (one subtraction, one multiply, then min/max). */
export function boundedOffset(component: GmmComponent, ell: number): number {
  const d = ell - component.lengthMean;
  const bound = EXTRAPOLATION_BOUND * component.lengthScale;
  return Math.min(Math.max(d, -bound), bound);
}

/**
 * docs/sampling.md §4b step 2: π_k ∝ w_k·N(ℓ; μ_ℓk, σ_ℓk²), in log space with the maximum subtracted, in file
 * order; a zero weight gives π_k = 0. The same binary64 operations, in the same order, as Python's
 * `conditional_weights` (Math.log/Math.exp may differ from Python's in the last bit).
 */
export function conditionalWeights(comps: ReadonlyArray<GmmComponent>, ell: number): Float64Array {
  const M = comps.length;
  const g = new Float64Array(M);
  let top = -Infinity;
  for (let k = 0; k < M; k++) {
    const c = comps[k]!;
    const z = (ell - c.lengthMean) / c.lengthScale;
    g[k] = c.weight > 0 ? Math.log(c.weight) - Math.log(c.lengthScale) - 0.5 * (z * z) : -Infinity;
    if (g[k]! > top) top = g[k]!;
  }
  const r = new Float64Array(M);
  let total = 0;
  for (let k = 0; k < M; k++) {
    r[k] = g[k]! > -Infinity ? Math.exp(g[k]! - top) : 0;
    total += r[k]!;
  }
  for (let k = 0; k < M; k++) r[k] = r[k]! / total;
  return r;
}

/** §4 step 3: the first k with u < Σ_{i≤k} w_i (binary64, file order); the last if rounding leaves none. */
export function chooseComponent(weights: ArrayLike<number>, u: number): number {
  let acc = 0;
  for (let k = 0; k < weights.length; k++) {
    acc += weights[k]!;
    if (u < acc) return k;
  }
  return weights.length - 1;
}

export function sampleCode(gmm: ActionGmm, requestedLength: number, seed: number): CodeSample {
  const length = clampLength(gmm, requestedLength);
  const rounded = roundLength(requestedLength);
  const interval = pickInterval(gmm, length);
  // Intervals cover every length of the trained range (docs/artifacts.md); this only guards a bad file.
  if (interval < 0) throw new RangeError(`no GMM interval of "${gmm.action}" contains length ${length}`);
  const comps = gmm.intervals[interval]!.components;
  const rng = new Xoshiro128(seed >>> 0);

  const u = rng.uniform();
  // §4b step 1: ℓ = (L − mean) / scale, for length-conditional files only.
  const st = gmm.conditioning === 'length' ? gmm.lengthStandardisation : undefined;
  if (gmm.conditioning === 'length' && !st) throw new RangeError(`the length-conditional GMM of "${gmm.action}" has no length_standardisation`);
  const ell = st ? (length - st.mean) / st.scale : NaN;
  const weights = st ? conditionalWeights(comps, ell) : Float64Array.from(comps, (c) => c.weight);
  const component = chooseComponent(weights, u);

  const D = gmm.betaDim;
  const { factor, slope } = comps[component]!;
  let mean = comps[component]!.mean;
  if (st && slope) {
    // §4b step 4: m_i = μ_i + b_i·d with the bounded offset d (a "diag" file without slope: b = 0, m = μ).
    const d = boundedOffset(comps[component]!, ell);
    const m = new Float64Array(D);
    for (let i = 0; i < D; i++) m[i] = mean[i]! + slope[i]! * d;
    mean = m;
  }
  const eps = rng.normals(D);
  const beta = new Float64Array(D);
  if (factor.kind === 'diag') {
    // The full rule below on L = diag(scale): the off-diagonal terms add exact zeros.
    for (let i = 0; i < D; i++) beta[i] = mean[i]! + factor.scale[i]! * eps[i]!;
  } else {
    const L = factor.packed;
    for (let i = 0, row = 0; i < D; row += ++i) {
      let s = 0;
      for (let j = 0; j <= i; j++) s += L[row + j]! * eps[j]!;
      beta[i] = mean[i]! + s;
    }
  }

  return { length, clamped: length !== rounded, interval, component, u, weights, epsilon: eps, beta, code: composeCode(gmm, beta) };
}

/** §4 step 5: the motion code of β with the action's mean action code α, as the decoder's float32 input. */
export function composeCode(gmm: ActionGmm, beta: ArrayLike<number>): Float32Array {
  const D = gmm.betaDim;
  const alpha = gmm.alphaMean;
  let code: Float32Array;
  if (gmm.composition === 'concat') {
    code = new Float32Array(D + gmm.alphaDim);
    code.set(beta);
    code.set(alpha, D);
  } else {
    code = new Float32Array(D);
    for (let i = 0; i < D; i++) code[i] = beta[i]! + alpha[i]!;
  }
  return code;
}
