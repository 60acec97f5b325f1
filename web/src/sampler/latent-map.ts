/**
 * The latent map's maths (docs/sampling.md §7): one action's PCA plane of the sequence codes β, the training
 * codes on it, the GMM components' projected ellipses, the lift of a map point back to a code, and the
 * code-plausibility ratio of the evaluation (inrmotion.evaluate.plausibility). Pure functions of decoded data.
 */
import { decodeField } from '../manifest/binary';
import { ArtifactError } from '../manifest/errors';
import type { LatentMapFile } from '../manifest/schema';
import type { ActionGmm } from './gmm';
import { conditionalWeights } from './sample';

export interface ActionMap {
  action: string;
  /** β's dimension D. */
  dim: number;
  /** m [D]: the mean of the action's training codes. */
  mean: Float64Array;
  /** P [2, D] row-major: two orthonormal principal axes. */
  axes: Float64Array;
  /** Fraction of the codes' variance along each axis. */
  explained: [number, number];
  /** The median nearest-training-code distance of draws at trained lengths (the ratio's denominator). */
  reference: number;
  /** [N, D] the training sequences' posterior means (float32 values). */
  codes: Float64Array;
  lengths: number[];
  sources: string[];
  /** [N, 2] the codes on the map. */
  points: Float64Array;
}

/** Decodes and checks one decoder's map file: every action's fields, sizes and finiteness. */
export function decodeLatentMap(file: LatentMapFile, name: string, betaDim: number): Map<string, ActionMap> {
  if (file.beta_dim !== betaDim) throw new ArtifactError(name, `beta_dim is ${file.beta_dim}, the decoder's is ${betaDim}`);
  const D = betaDim;
  const out = new Map<string, ActionMap>();
  for (const [action, a] of Object.entries(file.actions)) {
    const at = (f: string) => `actions.${action}.${f}`;
    const mean = decodeField(name, at('mean'), a.mean, 'float64', D, `${D} values`);
    const axes = decodeField(name, at('axes'), a.axes, 'float64', 2 * D, `2×${D}`);
    const codes = decodeField(name, at('codes'), a.codes, 'float32', a.count * D, `${a.count}×${D}`);
    for (const [k, l] of [[0, 0], [1, 1], [0, 1]] as const) {
      const d = dot(axes, k * D, axes, l * D, D);
      if (Math.abs(d - (k === l ? 1 : 0)) > 1e-6) throw new ArtifactError(name, `${at('axes')}: the two axes are not orthonormal (row ${k}·row ${l} = ${d}); re-export the model folder`);
    }
    const map: ActionMap = { action, dim: D, mean, axes, explained: [a.explained[0]!, a.explained[1]!], reference: a.plausibility_reference, codes, lengths: a.lengths, sources: a.sources, points: new Float64Array(2 * a.count) };
    for (let i = 0; i < a.count; i++) map.points.set(project(map, codes.subarray(i * D, (i + 1) * D)), 2 * i);
    out.set(action, map);
  }
  return out;
}

function dot(a: ArrayLike<number>, ao: number, b: ArrayLike<number>, bo: number, n: number): number {
  let s = 0;
  for (let i = 0; i < n; i++) s += a[ao + i]! * b[bo + i]!;
  return s;
}

/** p = P (β − m): where a code lies on the map. */
export function project(map: ActionMap, beta: ArrayLike<number>): [number, number] {
  const D = map.dim;
  let x = 0, y = 0;
  for (let i = 0; i < D; i++) {
    const d = beta[i]! - map.mean[i]!;
    x += map.axes[i]! * d;
    y += map.axes[D + i]! * d;
  }
  return [x, y];
}

/**
 * The code of map point p for a conditional draw β_s (docs/sampling.md §7):
 * β = m + Pᵀp + (I − PᵀP)(β_s − m) — p on the plane, the draw's residual off it. Computed as
 * β_i = β_s,i + Σ_k (p_k − c_k) P_ki with c = P(β_s − m), so P(β − m) = p up to rounding.
 */
export function liftPoint(map: ActionMap, point: readonly [number, number], drawn: ArrayLike<number>): Float64Array {
  const D = map.dim;
  const [cx, cy] = project(map, drawn);
  const dx = point[0] - cx, dy = point[1] - cy;
  const beta = new Float64Array(D);
  for (let i = 0; i < D; i++) beta[i] = drawn[i]! + dx * map.axes[i]! + dy * map.axes[D + i]!;
  return beta;
}

/** Training sequence i's posterior mean β (what its reconstruction decodes). */
export function sequenceCode(map: ActionMap, index: number): Float64Array {
  if (!(Number.isInteger(index) && index >= 0 && index < map.lengths.length)) throw new RangeError(`"${map.action}" has no training sequence ${index} (0–${map.lengths.length - 1})`);
  return map.codes.slice(index * map.dim, (index + 1) * map.dim);
}

/** min_i ‖β − μ_i‖ over the action's training codes (inrmotion.evaluate.plausibility.nearest_code_distance). */
export function nearestCodeDistance(map: ActionMap, beta: ArrayLike<number>): number {
  const D = map.dim;
  let best = Infinity;
  for (let n = 0; n < map.lengths.length; n++) {
    let s = 0;
    for (let i = 0; i < D; i++) {
      const d = map.codes[n * D + i]! - beta[i]!;
      s += d * d;
    }
    best = Math.min(best, s);
  }
  return Math.sqrt(best);
}

/** The evaluation's code plausibility for one code: nearest distance / the reference (≤ 1.5 is the bar). */
export function plausibilityRatio(map: ActionMap, beta: ArrayLike<number>): number {
  return nearestCodeDistance(map, beta) / map.reference;
}

/** The evaluation's bar on the ratio (inrmotion.evaluate.plausibility.RATIO_BAR). */
export const PLAUSIBILITY_BAR = 1.5;

export interface ProjectedComponent {
  /** The component's weight at `length` (π_k, §4b), or its file weight. */
  weight: number;
  centre: [number, number];
  /** The projected covariance P Σ Pᵀ: [xx, xy, yy]. */
  cov: [number, number, number];
}

/**
 * The GMM components on the map, of the interval that holds `length`: centre P(μ_k − m) (a length-conditional
 * component at its own mean length, offset 0) and covariance P L Lᵀ Pᵀ (the factor stored in the file).
 */
export function projectComponents(map: ActionMap, gmm: ActionGmm, length: number): ProjectedComponent[] {
  const D = map.dim;
  const iv = gmm.intervals.find((v) => v.start <= length && length <= v.end) ?? gmm.intervals[0]!;
  const st = gmm.lengthStandardisation;
  const weights = gmm.conditioning === 'length' && st ? conditionalWeights(iv.components, (length - st.mean) / st.scale) : iv.components.map((c) => c.weight);
  return iv.components.map((c, k) => {
    // Rows of P·L (2 × D): for a diagonal factor P_ki·s_i; for a packed lower-triangular one Σ_{i≥j} P_ki·L_ij.
    const pl = new Float64Array(2 * D);
    if (c.factor.kind === 'diag') {
      for (let i = 0; i < D; i++) {
        pl[i] = map.axes[i]! * c.factor.scale[i]!;
        pl[D + i] = map.axes[D + i]! * c.factor.scale[i]!;
      }
    } else {
      const L = c.factor.packed;
      for (let i = 0, row = 0; i < D; row += ++i) {
        for (let j = 0; j <= i; j++) {
          pl[j] = pl[j]! + map.axes[i]! * L[row + j]!;
          pl[D + j] = pl[D + j]! + map.axes[D + i]! * L[row + j]!;
        }
      }
    }
    return { weight: weights[k]!, centre: project(map, c.mean), cov: [dot(pl, 0, pl, 0, D), dot(pl, 0, pl, D, D), dot(pl, D, pl, D, D)] };
  });
}
