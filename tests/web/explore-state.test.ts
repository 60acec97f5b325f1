// The explore keys of the URL (ui/explore-state.ts): map point / training sequence, blend, sequence segments.
import { describe, expect, it } from 'vitest';
import { resolveState, serialiseState } from '../../web/src/ui/url-state';

const cat = {
  actions: [{ name: 'walk', min_length: 33, max_length: 147 }, { name: 'jump', min_length: 30, max_length: 89 }, { name: 'turn_left', min_length: 38, max_length: 150 }],
  decoders: ['mlp', 'transformer'],
};
const roundTrip = (q: string) => {
  const a = resolveState(q, cat);
  const b = resolveState(`?${serialiseState(a.state)}`, cat);
  return { a, b };
};

describe('explore URL state', () => {
  it('map point and sequence round-trip in the map view only', () => {
    const { a, b } = roundTrip('?view=map&point=1.23456789,-2&action=walk');
    expect(a.state.point).toEqual([1.2346, -2]);
    expect(b.state).toEqual(a.state);
    expect(serialiseState({ ...a.state, view: 'single' })).not.toMatch(/point=/);
    expect(roundTrip('?view=map&real=4').b.state.real).toBe(4);
  });
  it('blend round-trips (single view, and the blend preset), bad values are notices', () => {
    const { a, b } = roundTrip('?blend=0.25&seedB=9&mode=spherical');
    expect(a.state.blend).toEqual({ t: 0.25, seedB: 9, mode: 'spherical' });
    expect(b.state).toEqual(a.state);
    expect(roundTrip('?view=compare&preset=blend&blend=1&seedB=2').b.state.blend).toEqual({ t: 1, seedB: 2, mode: 'linear' });
    expect(resolveState('?blend=1.5&seedB=2', cat).notices[0]).toMatch(/from 0 to 1/);
    expect(resolveState('?blend=0.5&seedB=x', cat).notices[0]).toMatch(/seed B "x"/);
    expect(resolveState('?blend=0.5&seedB=1&mode=cubic', cat).notices[0]).toMatch(/Unknown blend mode "cubic"/);
  });
  it('sequence segments round-trip; lengths clamp to the action; unknown actions are left out with a notice', () => {
    const { a, b } = roundTrip('?view=sequence&seq=walk:60:0,jump:200:1,turn_left:40:7');
    expect(a.state.segments).toEqual([{ action: 'walk', length: 60, seed: 0 }, { action: 'jump', length: 89, seed: 1 }, { action: 'turn_left', length: 40, seed: 7 }]);
    expect(b.state).toEqual(a.state);
    const bad = resolveState('?view=sequence&seq=walk:60:0,moonwalk:40:1', cat);
    expect(bad.state.segments).toEqual([{ action: 'walk', length: 60, seed: 0 }]);
    expect(bad.notices[0]).toMatch(/"moonwalk:40:1"/);
  });
});
