/**
 * The URL state of the explore features, beside url-state.ts's: the latent map's clicked point or training
 * sequence (view=map: `point=x,y` / `real=i`), a blend of two seeds' codes (`blend=t&seedB=n&mode=linear|spherical`)
 * and a sequence of segments (view=sequence: `seq=walk:60:0,jump:40:1`). Parsing never fails: anything invalid
 * is dropped with a notice.
 */
import { BLEND_MODES } from '../sampler/blend';
import type { BlendMode } from '../sampler/blend';

export interface Blend {
  seedB: number;
  /** 0 = the first seed's code, 1 = seedB's. */
  t: number;
  mode: BlendMode;
}

export interface Segment {
  action: string;
  length: number;
  seed: number;
}

export interface ExploreState {
  /** view=map: the clicked map point (map units, 4 decimals), or null for the plain draw. */
  point: [number, number] | null;
  /** view=map: the training sequence (index in the action's map) whose reconstruction plays, or null. */
  real: number | null;
  blend: Blend | null;
  /** view=sequence: the timeline, played as one motion. */
  segments: Segment[];
}

export const MAX_SEGMENTS = 8;
const MAX_SEED = 0xffffffff;
/** Map coordinates are written with this many decimals, so a URL reproduces the clicked point exactly. */
export const POINT_DECIMALS = 4;

export const roundPoint = (v: number) => Number(v.toFixed(POINT_DECIMALS));

interface Catalogue {
  actions: ReadonlyArray<{ name: string; min_length: number; max_length: number }>;
}

export function defaultSegments(cat: Catalogue): Segment[] {
  const pick = (names: string[]) => cat.actions.find((a) => names.includes(a.name)) ?? cat.actions[0]!;
  const clamp = (a: Catalogue['actions'][number], n: number) => Math.min(a.max_length, Math.max(a.min_length, n));
  return ([[['walk'], 60], [['jump'], 40], [['roll'], 60]] as [string[], number][]).map(([names, n], i) => {
    const a = pick(names);
    return { action: a.name, length: clamp(a, n), seed: i };
  });
}

const whole = (s: string) => /^\d+$/.test(s.trim());
const decimal = /^-?\d+(\.\d+)?$/;

/** Only the keys the URL holds (valid ones): a query without explore keys leaves the state as it was. */
export function resolveExplore(search: string, cat: Catalogue, notices: string[]): Partial<ExploreState> {
  const q = new URLSearchParams(search);
  const out: Partial<ExploreState> = {};
  const point = q.get('point');
  if (point !== null) {
    const parts = point.split(',');
    if (parts.length === 2 && parts.every((p) => decimal.test(p.trim()) && Math.abs(Number(p)) < 1e6)) out.point = [roundPoint(Number(parts[0])), roundPoint(Number(parts[1]))];
    else notices.push(`Map point "${point}" is not two numbers "x,y"; showing the plain draw.`);
  }
  const real = q.get('real');
  if (real !== null) {
    if (whole(real)) out.real = Number(real); // the app checks it against the map once loaded
    else notices.push(`Training sequence "${real}" is not a whole number; showing the plain draw.`);
  }
  const blend = q.get('blend');
  if (blend !== null) {
    const t = Number(blend);
    const seedB = q.get('seedB') ?? '';
    const mode = q.get('mode') ?? 'linear';
    if (!(decimal.test(blend) && t >= 0 && t <= 1)) notices.push(`Blend "${blend}" must be a number from 0 to 1; showing no blend.`);
    else if (!(whole(seedB) && Number(seedB) <= MAX_SEED)) notices.push(`Blend seed B "${seedB}" is not a whole number from 0 to ${MAX_SEED}; showing no blend.`);
    else if (!(BLEND_MODES as readonly string[]).includes(mode)) notices.push(`Unknown blend mode "${mode}" (available: ${BLEND_MODES.join(', ')}); showing no blend.`);
    else out.blend = { t, seedB: Number(seedB), mode: mode as BlendMode };
  }
  const seq = q.get('seq');
  if (seq !== null) {
    const segs: Segment[] = [];
    const bad: string[] = [];
    for (const part of seq.split(',').filter(Boolean)) {
      const [action = '', length = '', seed = '0'] = part.split(':');
      const a = cat.actions.find((x) => x.name === action);
      if (!a || !whole(length) || !whole(seed) || Number(seed) > MAX_SEED) bad.push(part);
      else segs.push({ action, length: Math.min(a.max_length, Math.max(a.min_length, Number(length))), seed: Number(seed) });
    }
    if (bad.length) notices.push(`Sequence segments ${bad.map((b) => `"${b}"`).join(', ')} are not action:length:seed with a known action; they were left out.`);
    if (segs.length > MAX_SEGMENTS) notices.push(`A sequence holds at most ${MAX_SEGMENTS} segments; the rest were left out.`);
    if (segs.length) out.segments = segs.slice(0, MAX_SEGMENTS);
  }
  return out;
}

/** Adds the explore keys that apply to `view` to `q`. */
export function serialiseExplore(q: URLSearchParams, view: string, s: Partial<ExploreState>, preset?: string): void {
  if (view === 'map') {
    if (s.point) q.set('point', `${s.point[0]},${s.point[1]}`);
    else if (s.real !== null && s.real !== undefined) q.set('real', String(s.real));
  }
  if (s.blend && (view === 'single' || (view === 'compare' && preset === 'blend'))) {
    q.set('blend', String(s.blend.t));
    q.set('seedB', String(s.blend.seedB));
    q.set('mode', s.blend.mode);
  }
  if (view === 'sequence' && s.segments?.length) q.set('seq', s.segments.map((g) => `${g.action}:${g.length}:${g.seed}`).join(','));
}
