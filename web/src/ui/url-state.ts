/**
 * The shareable state in the URL (?action=walk&length=60&seed=3&decoder=mlp&view=compare&preset=fig4).
 * Parsing never fails: anything invalid is corrected to a valid value and reported as a notice.
 */

export const VIEWS = ['single', 'compare', 'gallery', 'map', 'sequence'] as const;
export type View = (typeof VIEWS)[number];
export const PRESETS = ['fig4', 'decoders', 'seeds', 'real', 'actor', 'blend'] as const;
export type Preset = (typeof PRESETS)[number];
export const FIGURES = ['body', 'sticks', 'both'] as const;
export type Figure = (typeof FIGURES)[number];
/** What a figure is drawn as when the URL does not say (chosen by looking: docs/web.md, "The body"). */
export const DEFAULT_FIGURE: Figure = 'body';
export const FEET = ['clean', 'raw'] as const;
export type Feet = (typeof FEET)[number];
/** Feet locked by default: skating 2.1× real as decoded, 0.95× locked (docs/evaluation.md, "Up close"). */
export const DEFAULT_FEET: Feet = 'clean';
export const MAX_SEED = 0xffffffff;
export const MIN_PANELS = 2;
export const MAX_PANELS = 6;
import { resolveExplore, serialiseExplore } from './explore-state';
import type { ExploreState } from './explore-state';

/** The explore keys (latent map, blend, sequence) are explore-state.ts's. */
export interface AppState extends Partial<ExploreState> {
  action: string;
  length: number;
  seed: number;
  decoder: string;
  view: View;
  preset: Preset;
  /** Panels of the "seeds" preset (2–6). */
  panels: number;
  /** Display only (no regeneration): the body, the sticks, or both. */
  figure: Figure;
  /** Display only: generated motions with their feet locked (kinematics/foot-lock.ts) or as decoded. */
  feet: Feet;
}

/** What the model offers, for validation. */
export interface Catalogue {
  actions: ReadonlyArray<{ name: string; min_length: number; max_length: number }>;
  decoders: ReadonlyArray<string>;
}

export interface Resolved {
  state: AppState;
  notices: string[];
}

export const DEFAULT_LENGTH = 60;

export function defaultState(cat: Catalogue): AppState {
  const action = cat.actions[0]!;
  return {
    action: action.name,
    length: clamp(DEFAULT_LENGTH, action.min_length, action.max_length),
    seed: 0,
    decoder: cat.decoders.includes('mlp') ? 'mlp' : cat.decoders[0]!,
    view: 'single',
    preset: 'fig4',
    panels: 4,
    figure: DEFAULT_FIGURE,
    feet: DEFAULT_FEET,
  };
}

const clamp = (v: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, v));
const isWhole = (s: string) => /^\d+$/.test(s.trim());

export function resolveState(search: string, cat: Catalogue): Resolved {
  const q = new URLSearchParams(search);
  const state = defaultState(cat);
  const notices: string[] = [];
  const names = cat.actions.map((a) => a.name);

  const action = q.get('action');
  if (action !== null) {
    if (names.includes(action)) state.action = action;
    else notices.push(`Unknown action "${action}" in the URL; showing "${state.action}" instead (available: ${names.join(', ')}).`);
  }
  const range = cat.actions.find((a) => a.name === state.action)!;
  state.length = clamp(state.length, range.min_length, range.max_length);

  const decoder = q.get('decoder');
  if (decoder !== null) {
    if (cat.decoders.includes(decoder)) state.decoder = decoder;
    else notices.push(`Unknown decoder "${decoder}" in the URL; using "${state.decoder}" (available: ${cat.decoders.join(', ')}).`);
  }

  const length = q.get('length');
  if (length !== null) {
    if (!isWhole(length)) {
      notices.push(`Length "${length}" is not a whole number of frames; using ${state.length}.`);
    } else {
      const n = Number(length);
      const c = clamp(n, range.min_length, range.max_length);
      if (c !== n) notices.push(`Length ${n} is outside the trained range of "${state.action}" (${range.min_length}–${range.max_length} frames); using ${c}.`);
      state.length = c;
    }
  }

  const seed = q.get('seed');
  if (seed !== null) {
    if (isWhole(seed) && Number(seed) <= MAX_SEED) state.seed = Number(seed);
    else notices.push(`Seed "${seed}" is not a whole number from 0 to ${MAX_SEED}; using ${state.seed}.`);
  }

  const view = q.get('view');
  if (view !== null) {
    if ((VIEWS as readonly string[]).includes(view)) state.view = view as View;
    else notices.push(`Unknown view "${view}" in the URL; showing "${state.view}" (available: ${VIEWS.join(', ')}).`);
  }

  const preset = q.get('preset');
  if (preset !== null) {
    if ((PRESETS as readonly string[]).includes(preset)) state.preset = preset as Preset;
    else notices.push(`Unknown compare preset "${preset}"; using "${state.preset}" (available: ${PRESETS.join(', ')}).`);
  }

  const panels = q.get('panels');
  if (panels !== null) {
    const n = Number(panels);
    if (isWhole(panels) && n >= MIN_PANELS && n <= MAX_PANELS) state.panels = n;
    else notices.push(`Panels "${panels}" must be a whole number from ${MIN_PANELS} to ${MAX_PANELS}; using ${state.panels}.`);
  }

  const figure = q.get('figure');
  if (figure !== null) {
    if ((FIGURES as readonly string[]).includes(figure)) state.figure = figure as Figure;
    else notices.push(`Unknown figure "${figure}" in the URL; drawing "${state.figure}" (available: ${FIGURES.join(', ')}).`);
  }
  const feet = q.get('feet');
  if (feet !== null) {
    if ((FEET as readonly string[]).includes(feet)) state.feet = feet as Feet;
    else notices.push(`Unknown feet "${feet}" in the URL; showing "${state.feet}" (available: ${FEET.join(', ')}).`);
  }
  Object.assign(state, resolveExplore(search, cat, notices));
  return { state, notices };
}

/** The query string for `state` (compare-only keys only in the compare view), without "?". */
export function serialiseState(state: AppState): string {
  const q = new URLSearchParams({
    action: state.action,
    length: String(state.length),
    seed: String(state.seed),
    decoder: state.decoder,
    view: state.view,
  });
  if (state.view === 'compare') {
    q.set('preset', state.preset);
    if (state.preset === 'seeds') q.set('panels', String(state.panels));
  }
  if (state.figure !== DEFAULT_FIGURE) q.set('figure', state.figure);
  if (state.feet !== DEFAULT_FEET) q.set('feet', state.feet);
  serialiseExplore(q, state.view, state, state.preset);
  return q.toString();
}
