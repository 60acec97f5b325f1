// URL state: parse ∘ serialise is the identity on valid states; each kind of bad input is corrected with a notice.
import { describe, expect, it } from 'vitest';
import { defaultState, resolveState, serialiseState } from '../../web/src/ui/url-state';
import type { AppState, Catalogue } from '../../web/src/ui/url-state';

const cat: Catalogue = {
  actions: [
    { name: 'walk', min_length: 32, max_length: 148 },
    { name: 'cartwheel', min_length: 40, max_length: 90 },
  ],
  decoders: ['mlp', 'transformer'],
};

describe('URL state', () => {
  it('round-trips every valid state', () => {
    const states: AppState[] = [
      { action: 'walk', length: 60, seed: 3, decoder: 'mlp', view: 'single', preset: 'fig4', panels: 4, figure: 'body', feet: 'clean' },
      { action: 'cartwheel', length: 90, seed: 4294967295, decoder: 'transformer', view: 'compare', preset: 'seeds', panels: 6, figure: 'sticks', feet: 'raw' },
      { action: 'walk', length: 32, seed: 0, decoder: 'transformer', view: 'compare', preset: 'real', panels: 4, figure: 'both', feet: 'clean' },
      { action: 'cartwheel', length: 40, seed: 17, decoder: 'mlp', view: 'gallery', preset: 'fig4', panels: 4, figure: 'sticks', feet: 'raw' },
    ];
    for (const s of states) {
      const { state, notices } = resolveState(`?${serialiseState(s)}`, cat);
      expect(notices).toEqual([]);
      expect(state).toEqual(s);
    }
  });

  it('parses the example of the issue', () => {
    const { state, notices } = resolveState('?action=walk&length=60&seed=3&decoder=mlp&view=compare', cat);
    expect(notices).toEqual([]);
    expect(state).toMatchObject({ action: 'walk', length: 60, seed: 3, decoder: 'mlp', view: 'compare' });
  });

  it('an empty query is the default state', () => {
    expect(resolveState('', cat)).toEqual({ state: defaultState(cat), notices: [] });
  });

  const bad: [string, RegExp, Partial<AppState>][] = [
    ['?action=moonwalk', /Unknown action "moonwalk"/, { action: 'walk' }],
    ['?decoder=lstm', /Unknown decoder "lstm"/, { decoder: 'mlp' }],
    ['?action=cartwheel&length=500', /outside the trained range.*40–90.*using 90/, { length: 90 }],
    ['?action=walk&length=3', /outside the trained range.*using 32/, { length: 32 }],
    ['?length=sixty', /not a whole number of frames/, { length: 60 }],
    ['?seed=abc', /Seed "abc" is not a whole number/, { seed: 0 }],
    ['?seed=-4', /Seed "-4"/, { seed: 0 }],
    ['?seed=4294967296', /Seed "4294967296"/, { seed: 0 }],
    ['?view=grid', /Unknown view "grid"/, { view: 'single' }],
    ['?view=compare&preset=fig9', /Unknown compare preset/, { preset: 'fig4' }],
    ['?view=compare&preset=seeds&panels=9', /Panels "9"/, { panels: 4 }],
  ];
  for (const [query, message, fixed] of bad) {
    it(`corrects ${query} with a notice`, () => {
      const { state, notices } = resolveState(query, cat);
      expect(notices).toHaveLength(1);
      expect(notices[0]).toMatch(message);
      expect(state).toMatchObject(fixed);
      // The corrected state is itself valid: it round-trips without notices.
      expect(resolveState(`?${serialiseState(state)}`, cat).notices).toEqual([]);
    });
  }

  // Pinned by the mutation run (docs/testing.md): exact notices, boundaries, what a share link carries.
  it('prefers the MLP as the default decoder wherever it is listed', () => {
    expect(defaultState({ ...cat, decoders: ['transformer', 'mlp'] }).decoder).toBe('mlp');
    expect(defaultState({ ...cat, decoders: ['transformer'] }).decoder).toBe('transformer');
  });

  it('notices list what is available, comma-separated', () => {
    const notice = (q: string) => resolveState(q, cat).notices[0];
    expect(notice('?action=moonwalk')).toBe('Unknown action "moonwalk" in the URL; showing "walk" instead (available: walk, cartwheel).');
    expect(notice('?decoder=lstm')).toBe('Unknown decoder "lstm" in the URL; using "mlp" (available: mlp, transformer).');
    expect(notice('?view=grid')).toBe('Unknown view "grid" in the URL; showing "single" (available: single, compare, gallery, map, sequence).');
    expect(notice('?preset=fig9')).toBe('Unknown compare preset "fig9"; using "fig4" (available: fig4, decoders, seeds, real, actor, blend).');
  });

  it('a whole number is digits only (surrounding spaces allowed), for lengths and panels', () => {
    expect(resolveState('?length=60abc', cat)).toMatchObject({ state: { length: 60 }, notices: [expect.stringMatching(/^Length "60abc" is not a whole number/)] });
    expect(resolveState('?length=%2070', cat)).toEqual({ state: { ...defaultState(cat), length: 70 }, notices: [] });
    expect(resolveState('?panels=3x', cat).notices).toHaveLength(1);
  });

  it('panels run from 2 to 6 inclusive', () => {
    for (const [panels, ok] of [['1', false], ['2', true], ['6', true], ['7', false]] as const) {
      const { state, notices } = resolveState(`?view=compare&preset=seeds&panels=${panels}`, cat);
      expect([state.panels, notices.length]).toEqual(ok ? [Number(panels), 0] : [4, 1]);
    }
  });

  it('a link carries the preset only in the compare view, and panels only for the seeds preset', () => {
    const base: AppState = { action: 'walk', length: 60, seed: 3, decoder: 'mlp', view: 'single', preset: 'seeds', panels: 5, figure: 'body', feet: 'clean' };
    expect(serialiseState(base)).toBe('action=walk&length=60&seed=3&decoder=mlp&view=single');
    expect(serialiseState({ ...base, view: 'compare', preset: 'real' })).toBe('action=walk&length=60&seed=3&decoder=mlp&view=compare&preset=real');
    expect(serialiseState({ ...base, view: 'compare' })).toBe('action=walk&length=60&seed=3&decoder=mlp&view=compare&preset=seeds&panels=5');
  });

  it('feet=clean|raw: parsed, written only when not the default (clean), anything else corrected with a notice', () => {
    expect(defaultState(cat).feet).toBe('clean');
    expect(resolveState('?feet=raw', cat)).toEqual({ state: { ...defaultState(cat), feet: 'raw' }, notices: [] });
    expect(serialiseState(defaultState(cat))).not.toContain('feet');
    expect(serialiseState({ ...defaultState(cat), feet: 'raw' })).toContain('feet=raw');
    const bad = resolveState('?feet=<b>x</b>', cat);
    expect(bad.state.feet).toBe('clean');
    expect(bad.notices).toEqual([expect.stringContaining('Unknown feet')]);
  });

  it('figure=body|sticks|both: parsed, written only when not the default, anything else corrected with a notice', () => {
    for (const f of ['body', 'sticks', 'both'] as const) expect(resolveState(`?figure=${f}`, cat)).toEqual({ state: { ...defaultState(cat), figure: f }, notices: [] });
    const base = defaultState(cat);
    expect(serialiseState(base)).not.toContain('figure');
    expect(serialiseState({ ...base, figure: base.figure === 'sticks' ? 'both' : 'sticks' })).toMatch(/&figure=(sticks|both)$/);
    const { state, notices } = resolveState('?figure=mesh', cat);
    expect(state.figure).toBe(base.figure);
    expect(notices).toEqual([`Unknown figure "mesh" in the URL; drawing "${base.figure}" (available: body, sticks, both).`]);
  });
});
