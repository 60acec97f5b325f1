/**
 * Codes other than a plain draw, behind the generator's door: a latent-map point (docs/sampling.md §7), a
 * training sequence's reconstruction, a blend of two seeds' codes (§8). A steer is plain data (URL- and
 * worker-safe); this module turns it into a CodeSample with the sampler's maths, and describes the map as plain
 * points and ellipses for the UI, which never sees GMMs or PCA axes.
 */
import type { ModelFolder } from '../manifest/model-folder';
import { blendCodes } from '../sampler/blend';
import type { BlendMode } from '../sampler/blend';
import { liftPoint, plausibilityRatio, project, projectComponents, sequenceCode } from '../sampler/latent-map';
import type { ActionMap, ProjectedComponent } from '../sampler/latent-map';
import { composeCode, sampleCode } from '../sampler/sample';
import type { CodeSample } from '../sampler/sample';

export type CodeSteer =
  /** β = the lift of this map point with the (action, length, seed) draw's residual off the plane. */
  | { kind: 'point'; point: [number, number] }
  /** β = training sequence `index`'s posterior mean (of the action, in the map's order), at its own length. */
  | { kind: 'sequence'; index: number }
  /** β = blend(draw of seed, draw of seedB, t) at the same action and length. */
  | { kind: 'blend'; seedB: number; t: number; mode: BlendMode };

export class MapUnavailableError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'MapUnavailableError';
  }
}

/** The action's map for a decoder, or an error saying plainly why this folder has none. */
export async function actionMap(model: ModelFolder, decoder: string, action: string): Promise<ActionMap> {
  const info = model.decoder(decoder);
  if (info.prior) throw new MapUnavailableError(`The ${info.label} decoder samples its codes from N(0, I); it has no training sequence codes to map.`);
  const maps = await model.latentMap(decoder);
  if (!maps) throw new MapUnavailableError(`No latent map is available for this model folder ("${model.manifest.name}", ${info.label}): it was exported before maps were added. Re-export it with inrmotion export to see its map.`);
  const map = maps.get(action);
  if (!map) throw new MapUnavailableError(`The latent map of the ${info.label} decoder has no entry for "${action}".`);
  return map;
}

/** Applies `steer` to the plain draw `drawn` of (action, length, seed). */
export async function steerSample(model: ModelFolder, decoder: string, action: string, drawn: CodeSample, steer: CodeSteer): Promise<CodeSample> {
  const gmm = await model.gmm(decoder, action);
  let beta: Float64Array;
  let length = drawn.length;
  if (steer.kind === 'blend') {
    const other = sampleCode(gmm, drawn.length, steer.seedB);
    beta = blendCodes(drawn.beta, other.beta, steer.t, steer.mode);
  } else {
    const map = await actionMap(model, decoder, action);
    if (steer.kind === 'point') beta = liftPoint(map, steer.point, drawn.beta);
    else {
      const n = map.lengths.length;
      if (!(Number.isInteger(steer.index) && steer.index >= 0 && steer.index < n)) throw new MapUnavailableError(`"${action}" has ${n} training sequences (0–${n - 1}); sequence ${steer.index} does not exist.`);
      beta = sequenceCode(map, steer.index);
      length = map.lengths[steer.index]!;
    }
  }
  return { ...drawn, length, beta, code: composeCode(gmm, beta) };
}

export interface MapPoint {
  x: number;
  y: number;
  length: number;
  source: string;
}

/** What the map view draws: plain numbers only. */
export interface MapPicture {
  action: string;
  points: MapPoint[];
  components: ProjectedComponent[];
  explained: [number, number];
}

export async function mapPicture(model: ModelFolder, decoder: string, action: string, length: number): Promise<MapPicture> {
  const map = await actionMap(model, decoder, action);
  const gmm = await model.gmm(decoder, action);
  const points = map.lengths.map((n, i) => ({ x: map.points[2 * i]!, y: map.points[2 * i + 1]!, length: n, source: map.sources[i]! }));
  return { action, points, components: projectComponents(map, gmm, length), explained: map.explained };
}

/** Where a code lies on its action's map and how plausible it is; null when there is no map. */
export async function placeCode(model: ModelFolder, decoder: string, action: string, beta: ArrayLike<number>): Promise<{ point: [number, number]; plausibility: number } | null> {
  try {
    const map = await actionMap(model, decoder, action);
    return { point: project(map, beta), plausibility: plausibilityRatio(map, beta) };
  } catch (err) {
    if (err instanceof MapUnavailableError) return null;
    throw err;
  }
}
