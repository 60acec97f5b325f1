/** Drawing one motion code for (action, length, seed): docs/sampling.md §4, in its order of draws. */
import type { ActionGmm } from './gmm';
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
  epsilon: Float64Array;
  beta: Float64Array;
  /** The composed code, as the decoder's float32 input. */
  code: Float32Array;
}

export function clampLength(gmm: ActionGmm, length: number): number {
  return Math.min(gmm.maxLength, Math.max(gmm.minLength, Math.round(length)));
}

export function sampleCode(gmm: ActionGmm, requestedLength: number, seed: number): CodeSample {
  const length = clampLength(gmm, requestedLength);
  const interval = pickInterval(gmm, length);
  // Intervals cover every length of the trained range (docs/artifacts.md); this only guards a bad file.
  if (interval < 0) throw new RangeError(`no GMM interval of "${gmm.action}" contains length ${length}`);
  const comps = gmm.intervals[interval]!.components;
  const rng = new Xoshiro128(seed >>> 0);

  const u = rng.uniform();
  let acc = 0;
  let component = comps.length - 1;
  for (let k = 0; k < comps.length; k++) {
    acc += comps[k]!.weight;
    if (u < acc) {
      component = k;
      break;
    }
  }

  const D = gmm.betaDim;
  const { mean, factor } = comps[component]!;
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
  return { length, clamped: length !== requestedLength, interval, component, u, epsilon: eps, beta, code };
}
