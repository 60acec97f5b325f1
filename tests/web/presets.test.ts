// What each view shows, from the shipped manifest: Fig. 4 lengths clamped to the action's range, one panel per
// decoder, consecutive seeds (wrapping at 2^32), generated + real, one gallery cell per action.
import { describe, expect, it } from 'vitest';
import type { Manifest } from '../../web/src/manifest/schema';
import { defaultState } from '../../web/src/ui/url-state';
import type { AppState } from '../../web/src/ui/url-state';
import { comparePanels, galleryPanels, panelsFor } from '../../web/src/views/presets';
import { modelJson } from './helpers';

const manifest = modelJson<Manifest>('manifest.json');
const base: AppState = defaultState({ actions: manifest.actions, decoders: manifest.decoders.map((d) => d.id) });
const lengths = (s: AppState) => comparePanels(s, manifest).map((p) => (p.kind === 'generated' ? p.request.length : p.kind === 'real' ? p.length : 0));

describe('view presets on the shipped manifest', () => {
  it('Fig. 4: 40, 60, 120 frames, each clamped to the action range', () => {
    for (const a of manifest.actions) {
      const clamp = (v: number) => Math.min(a.max_length, Math.max(a.min_length, v));
      expect(lengths({ ...base, action: a.name, preset: 'fig4' })).toEqual([40, 60, 120].map(clamp));
    }
  });

  it('decoders: one panel per shipped decoder, same action, length and seed', () => {
    const p = comparePanels({ ...base, preset: 'decoders', seed: 9 }, manifest);
    expect(p.map((x) => (x.kind === 'generated' ? x.request.decoder : ''))).toEqual(manifest.decoders.map((d) => d.id));
    expect(new Set(p.map((x) => (x.kind === 'generated' ? `${x.request.action}/${x.request.length}/${x.request.seed}` : '')))).toEqual(new Set([`${base.action}/${base.length}/9`]));
  });

  it('seeds: 2–6 consecutive seeds, wrapping at 2^32', () => {
    for (let n = 2; n <= 6; n++) {
      const p = comparePanels({ ...base, preset: 'seeds', panels: n, seed: 2 ** 32 - 2 }, manifest);
      expect(p.map((x) => (x.kind === 'generated' ? x.request.seed : -1))).toEqual([2 ** 32 - 2, 2 ** 32 - 1, 0, 1, 2, 3].slice(0, n));
    }
  });

  it('real: the generated motion and a real one of the same action and length', () => {
    expect(comparePanels({ ...base, preset: 'real' }, manifest)).toEqual([
      { kind: 'generated', request: { action: base.action, length: base.length, seed: base.seed, decoder: base.decoder } },
      { kind: 'real', action: base.action, length: base.length },
    ]);
  });

  it('gallery: every action once, lengths inside each range; single: one panel', () => {
    const g = galleryPanels({ ...base, length: 10_000 }, manifest);
    expect(g.map((x) => (x.kind === 'generated' ? x.request.action : ''))).toEqual(manifest.actions.map((a) => a.name));
    g.forEach((x, i) => expect(x.kind === 'generated' && x.request.length).toBe(manifest.actions[i]!.max_length));
    expect(panelsFor(base, manifest)).toHaveLength(1);
  });
});
