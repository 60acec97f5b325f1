/**
 * What each view shows, as a list of panel requests: the single motion, the compare presets, the gallery.
 * Pure functions of the app state and the manifest, so tests and the URL can rely on them.
 */
import type { GenerateRequest } from '../generator/motion-generator';
import type { Manifest } from '../manifest/schema';
import { defaultSegments } from '../ui/explore-state';
import type { Segment } from '../ui/explore-state';
import type { AppState, Preset } from '../ui/url-state';

export type PanelRequest =
  | { kind: 'generated'; request: GenerateRequest }
  | { kind: 'real'; action: string; length: number }
  /** Segments decoded one by one and stitched into one motion (generator/stitch.ts). */
  | { kind: 'sequence'; segments: Segment[]; decoder: string };

export const PRESET_LABELS: Record<Preset, string> = {
  fig4: 'Fig. 4: 40 / 60 / 120 frames',
  decoders: 'MLP vs Transformer',
  seeds: 'Several seeds',
  real: 'Generated vs real',
  actor: 'INR vs ACTOR: 40 / 60 / 120 frames',
  blend: 'A → B in 5 steps',
};

/** The blend preset's t values: A, three in-between codes, B. */
export const BLEND_STEPS = [0, 0.25, 0.5, 0.75, 1] as const;

/** The blend of the state, or A → (seed + 1) linearly when none is set yet. */
export function blendOf(s: AppState): NonNullable<AppState['blend']> {
  return s.blend ?? { seedB: (s.seed + 1) % 2 ** 32, t: 0.5, mode: 'linear' };
}

/** The paper's Fig. 4 lengths (frames). */
export const FIG4_LENGTHS = [40, 60, 120] as const;

const clamp = (v: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, v));

export function singlePanels(s: AppState): PanelRequest[] {
  const request: GenerateRequest = { action: s.action, length: s.length, seed: s.seed, decoder: s.decoder };
  if (s.blend) request.steer = { kind: 'blend', ...s.blend };
  return [{ kind: 'generated', request }];
}

/** The map view's motion: the clicked point's code, a training sequence's reconstruction, or the plain draw. */
export function mapPanels(s: AppState): PanelRequest[] {
  const request: GenerateRequest = { action: s.action, length: s.length, seed: s.seed, decoder: s.decoder };
  if (s.point) request.steer = { kind: 'point', point: s.point };
  else if (s.real !== null && s.real !== undefined) request.steer = { kind: 'sequence', index: s.real };
  return [{ kind: 'generated', request }];
}

export function comparePanels(s: AppState, m: Manifest): PanelRequest[] {
  const a = m.actions.find((x) => x.name === s.action)!;
  const gen = (over: Partial<GenerateRequest>): PanelRequest => ({
    kind: 'generated',
    request: { action: s.action, length: s.length, seed: s.seed, decoder: s.decoder, ...over },
  });
  switch (s.preset) {
    case 'fig4':
      return FIG4_LENGTHS.map((L) => gen({ length: clamp(L, a.min_length, a.max_length) }));
    case 'decoders':
      return m.decoders.map((d) => gen({ decoder: d.id }));
    case 'seeds':
      return Array.from({ length: s.panels }, (_, i) => gen({ seed: (s.seed + i) % 2 ** 32 }));
    case 'real':
      return [gen({}), { kind: 'real', action: s.action, length: s.length }];
    case 'actor': {
      // Two rows × the Fig. 4 lengths: the chosen INR decoder (the first INR one if ACTOR is chosen), then ACTOR.
      const actor = m.decoders.find((d) => d.architecture === 'actor');
      const inr = s.decoder !== actor?.id ? s.decoder : m.decoders.find((d) => d.architecture !== 'actor')!.id;
      const rows = actor ? [inr, actor.id] : [inr];
      return rows.flatMap((decoder) => FIG4_LENGTHS.map((L) => gen({ decoder, length: clamp(L, a.min_length, a.max_length) })));
    }
    case 'blend': {
      const b = blendOf(s);
      return BLEND_STEPS.map((t) => gen({ steer: { kind: 'blend', seedB: b.seedB, t, mode: b.mode } }));
    }
  }
}

/** One cell per action, at the current seed and decoder and a length inside each action's range. */
export function galleryPanels(s: AppState, m: Manifest): PanelRequest[] {
  return m.actions.map((a) => ({
    kind: 'generated',
    request: { action: a.name, length: clamp(s.length, a.min_length, a.max_length), seed: s.seed, decoder: s.decoder },
  }));
}

export function panelsFor(s: AppState, m: Manifest): PanelRequest[] {
  if (s.view === 'compare') return comparePanels(s, m);
  if (s.view === 'gallery') return galleryPanels(s, m);
  if (s.view === 'map') return mapPanels(s);
  if (s.view === 'sequence') return [{ kind: 'sequence', segments: s.segments ?? defaultSegments(m), decoder: s.decoder }];
  return singlePanels(s);
}
