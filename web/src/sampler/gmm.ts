/** One action's length-conditional GMM, decoded from its JSON file (docs/artifacts.md) for sampling. */
import { decodeFloats } from '../manifest/binary';
import { ArtifactError } from '../manifest/errors';
import type { GmmFile } from '../manifest/schema';

/** The component's Cholesky factor L (β = μ + L·ε): full, or diagonal (L = diag(scale)). */
export type CovarianceFactor =
  /** Lower triangle packed row by row: L00, L10, L11, L20, … */
  | { kind: 'full'; packed: Float64Array }
  /** The standard deviations: the diagonal of L. */
  | { kind: 'diag'; scale: Float64Array };

export interface GmmComponent {
  weight: number;
  mean: Float64Array;
  factor: CovarianceFactor;
}

export interface GmmInterval {
  start: number;
  end: number;
  components: GmmComponent[];
}

export interface ActionGmm {
  action: string;
  composition: 'concat' | 'add';
  betaDim: number;
  alphaDim: number;
  alphaMean: Float64Array;
  intervals: GmmInterval[];
  /** The trained length range: the union of the intervals. */
  minLength: number;
  maxLength: number;
}

/** Decodes the base64 arrays; `file` names the GMM file in errors. */
export function decodeGmm(g: GmmFile, file: string): ActionGmm {
  const D = g.beta_dim;
  const packed = (D * (D + 1)) / 2;
  const diag = g.covariance === 'diag';
  if (g.composition === 'add' && g.alpha_dim !== D) {
    throw new ArtifactError(file, `composition "add" needs alpha_dim = beta_dim, got ${g.alpha_dim} and ${D}`);
  }
  const intervals = g.intervals.map((iv, i) => ({
    start: iv.start,
    end: iv.end,
    components: iv.components.map((c, k) => {
      const where = `intervals.${i}.components.${k}`;
      const mean = decodeFloats(c.mean, g.dtype, D);
      if (!mean) throw new ArtifactError(file, `${where}.mean: expected ${D} ${g.dtype} values (beta_dim)`);
      let factor: CovarianceFactor;
      if (diag) {
        const scale = decodeFloats(c.scale ?? '', g.dtype, D);
        if (!scale) throw new ArtifactError(file, `${where}.scale: expected ${D} ${g.dtype} values (beta_dim)`);
        factor = { kind: 'diag', scale };
      } else {
        const values = decodeFloats(c.cholesky ?? '', g.dtype, packed);
        if (!values) throw new ArtifactError(file, `${where}.cholesky: expected ${packed} ${g.dtype} values (beta_dim·(beta_dim+1)/2)`);
        factor = { kind: 'full', packed: values };
      }
      return { weight: c.weight, mean, factor };
    }),
  }));
  return {
    action: g.action,
    composition: g.composition,
    betaDim: D,
    alphaDim: g.alpha_dim,
    alphaMean: Float64Array.from(g.alpha_mean),
    intervals,
    minLength: Math.min(...intervals.map((iv) => iv.start)),
    maxLength: Math.max(...intervals.map((iv) => iv.end)),
  };
}

/**
 * docs/sampling.md §4.1: the interval containing `length`, nearest midpoint first, ties to the lower index.
 * The caller clamps the length to the trained range first; -1 means it did not.
 */
export function pickInterval(gmm: ActionGmm, length: number): number {
  let best = -1;
  let bestDist = Infinity;
  gmm.intervals.forEach((iv, i) => {
    if (iv.start <= length && length <= iv.end) {
      const dist = Math.abs((iv.start + iv.end) / 2 - length);
      if (dist < bestDist) {
        best = i;
        bestDist = dist;
      }
    }
  });
  return best;
}
