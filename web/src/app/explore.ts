/**
 * The explore features beside the app's core loop: the latent map (view=map), blending two seeds' codes
 * (single view, and the compare preset "A → B in 5 steps") and sequences of segments (view=sequence). The app
 * calls in at four points (adjust a state change, describe a panel, produce a sequence, after each panel/round);
 * everything else — the map overlay, the blend and sequence controls, their probe — lives here.
 */
import { MapUnavailableError, mapPicture, placeCode } from '../generator/code-steer';
import type { GeneratedMotion, GenerateRequest, Motion, MotionGenerator } from '../generator/motion-generator';
import { generateSequence } from '../generator/sequence';
import type { SequenceMotion } from '../generator/sequence';
import { SEAM_BLEND_FRAMES } from '../generator/stitch';
import { PLAUSIBILITY_BAR } from '../sampler/latent-map';
import { byId, el } from '../ui/dom';
import { defaultSegments, MAX_SEGMENTS } from '../ui/explore-state';
import type { Segment } from '../ui/explore-state';
import { LatentMapView } from '../ui/latent-map-view';
import type { Notices } from '../ui/notices';
import type { AppState } from '../ui/url-state';
import { blendOf } from '../views/presets';
import type { PanelRequest } from '../views/presets';

export interface ExploreProbe {
  map: { state: 'ready' | 'unavailable' | 'loading'; points: number; code: [number, number] | null; requested: [number, number] | null; notice: string; toClient: (p: [number, number]) => [number, number] | null };
  /** Per panel of the last round: a digest of the decoded motion (FNV-1a over its float32 bytes) and its code's plausibility. */
  panels: { digest: string; plausibility: number | null }[];
  sequence: { segments: { action: string; length: number; seed: number; start: number }[]; root: number[] } | null;
}

type Update = (change: Partial<AppState>, opts?: { debounce?: boolean }) => void;

export function digest(values: Float32Array): string {
  const bytes = new Uint8Array(values.buffer, values.byteOffset, values.byteLength);
  let h = 0x811c9dc5;
  for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i]!, 0x01000193) >>> 0;
  return `${h.toString(16).padStart(8, '0')}:${values.length}`;
}

export class Explore {
  readonly probe: ExploreProbe;
  private readonly map: LatentMapView;
  private mapKey = '';
  private state!: AppState;
  private readonly blendOn = byId<HTMLInputElement>('blend-on');
  private readonly blendSeed = byId<HTMLInputElement>('blend-seed');
  private readonly blendT = byId<HTMLInputElement>('blend-t');
  private readonly blendOut = byId<HTMLOutputElement>('blend-out');
  private readonly blendNote = byId('blend-plausibility');
  private readonly modes = [...document.querySelectorAll<HTMLInputElement>('#blend-modes input')];
  private readonly segmentList = byId<HTMLOListElement>('segments');

  constructor(
    private readonly generator: MotionGenerator,
    private readonly notices: Notices,
    private readonly update: Update,
  ) {
    this.map = new LatentMapView(byId('latent-map'), (point) => this.update({ point, real: null }), (index) => this.pickSequence(index));
    this.probe = { map: { state: 'loading', points: 0, code: null, requested: null, notice: '', toClient: (p) => this.map.toClient(p) }, panels: [], sequence: null };
    const blend = () => blendOf(this.state);
    this.blendOn.addEventListener('change', () => this.update({ blend: this.blendOn.checked ? blend() : null }));
    this.blendT.addEventListener('input', () => this.update({ blend: { ...blend(), t: Number(this.blendT.value) } }, { debounce: true }));
    this.blendSeed.addEventListener('change', () => {
      const v = this.blendSeed.value.trim();
      if (/^\d+$/.test(v) && Number(v) <= 0xffffffff) this.update({ blend: { ...blend(), seedB: Number(v) } });
      else this.blendSeed.value = String(blend().seedB);
    });
    for (const m of this.modes) m.addEventListener('change', () => m.checked && this.update({ blend: { ...blend(), mode: m.value === 'spherical' ? 'spherical' : 'linear' } }));
    byId('blend-steps').addEventListener('click', () => this.update({ view: 'compare', preset: 'blend', blend: blend() }));
    byId('add-segment').addEventListener('click', () => {
      const segs = this.state.segments ?? defaultSegments(this.generator.model.manifest);
      if (segs.length >= MAX_SEGMENTS) return this.notices.show(`A sequence holds at most ${MAX_SEGMENTS} segments.`);
      const a = this.generator.model.manifest.actions.find((x) => x.name === this.state.action)!;
      this.update({ segments: [...segs, { action: a.name, length: Math.min(a.max_length, Math.max(a.min_length, this.state.length)), seed: this.state.seed }] });
    });
  }

  /** A state change, adjusted: a map point or sequence belongs to one action and decoder (their own PCA). */
  adjust(prev: AppState, change: Partial<AppState>): Partial<AppState> {
    const moved = (change.action !== undefined && change.action !== prev.action) || (change.decoder !== undefined && change.decoder !== prev.decoder);
    const redrawn = change.seed !== undefined || change.length !== undefined;
    if (moved) return { point: null, real: null, ...change };
    if (redrawn && prev.real !== null && prev.real !== undefined && !('real' in change)) return { real: null, ...change };
    return change;
  }

  /** Syncs the blend and sequence controls with the state. */
  render(state: AppState): void {
    this.state = state;
    const b = blendOf(state);
    this.blendOn.checked = Boolean(state.blend);
    this.blendT.value = String(b.t);
    this.blendT.disabled = !state.blend && !(state.view === 'compare' && state.preset === 'blend');
    this.blendOut.textContent = `t = ${b.t.toFixed(2)} · seed ${state.seed} → ${b.seedB}`;
    if (document.activeElement !== this.blendSeed) this.blendSeed.value = String(b.seedB);
    for (const m of this.modes) m.checked = m.value === b.mode;
    this.renderSegments(state.segments ?? defaultSegments(this.generator.model.manifest));
  }

  private renderSegments(segs: Segment[]): void {
    const actions = this.generator.model.manifest.actions;
    const set = (i: number, s: Partial<Segment>) => this.update({ segments: segs.map((g, k) => (k === i ? { ...g, ...s } : g)) });
    this.segmentList.replaceChildren(...segs.map((g, i) => {
      const li = el('li', 'segment');
      const action = el('select');
      action.setAttribute('aria-label', `Segment ${i + 1} action`);
      for (const a of actions) action.append(new Option(a.label, a.name, false, a.name === g.action));
      action.addEventListener('change', () => {
        const a = actions.find((x) => x.name === action.value)!;
        set(i, { action: a.name, length: Math.min(a.max_length, Math.max(a.min_length, g.length)) });
      });
      const range = actions.find((x) => x.name === g.action)!;
      const length = el('input');
      Object.assign(length, { type: 'number', min: String(range.min_length), max: String(range.max_length), value: String(g.length) });
      length.setAttribute('aria-label', `Segment ${i + 1} length (frames)`);
      length.addEventListener('change', () => {
        const n = Math.round(Number(length.value));
        if (Number.isFinite(n)) set(i, { length: Math.min(range.max_length, Math.max(range.min_length, n)) });
      });
      const seed = el('input');
      Object.assign(seed, { type: 'number', min: '0', max: '4294967295', value: String(g.seed) });
      seed.setAttribute('aria-label', `Segment ${i + 1} seed`);
      seed.addEventListener('change', () => /^\d+$/.test(seed.value) && Number(seed.value) <= 0xffffffff && set(i, { seed: Number(seed.value) }));
      const remove = el('button', 'button ghost segment-remove', '✕');
      remove.type = 'button';
      remove.title = `Remove segment ${i + 1}`;
      remove.disabled = segs.length <= 1;
      remove.addEventListener('click', () => this.update({ segments: segs.filter((_, k) => k !== i) }));
      li.append(action, length, seed, remove);
      return li;
    }));
  }

  /** Details of a generated panel whose code is steered (null: the app's own). */
  describe(r: GenerateRequest): string | null {
    const s = r.steer;
    if (!s) return null;
    if (s.kind === 'blend') return `seed ${r.seed} → ${s.seedB} · t = ${s.t} (${s.mode})`;
    if (s.kind === 'point') return `map point (${s.point[0]}, ${s.point[1]}) · ${r.length} frames · seed ${r.seed}`;
    return `training sequence ${s.index}: its reconstruction`;
  }

  /** The panels this module makes: a sequence, or a map-steered code (the plain draw, with a notice, when the folder has no map). */
  produce(req: PanelRequest): Promise<Motion> | null {
    if (req.kind === 'sequence') return generateSequence(this.generator, req.segments, req.decoder);
    if (req.kind !== 'generated' || !req.request.steer || req.request.steer.kind === 'blend') return null;
    const { steer, ...plain } = req.request;
    return this.generator.generate(req.request).catch((err: unknown) => {
      if (!(err instanceof MapUnavailableError)) throw err;
      this.notices.show(`${err.message} Showing the plain draw (seed ${plain.seed}) instead of the ${steer.kind === 'point' ? 'map point' : 'training sequence'}.`);
      return this.generator.generate(plain);
    });
  }

  private pickSequence(index: number): void {
    this.update({ real: index, point: null });
  }

  /** After each panel of a round: the probe's digest and the code's plausibility. */
  async afterPanel(index: number, motion: Motion | null, round: () => boolean): Promise<void> {
    if (index === 0) this.probe.panels = [];
    const g = motion && 'motion' in motion ? (motion as GeneratedMotion) : null;
    // The plausibility is shown for blends and on the map only: no map file is loaded for other views.
    const s = this.state;
    const wanted = s.view === 'map' || (s.view === 'single' && s.blend) || (s.view === 'compare' && s.preset === 'blend');
    const placed = wanted && g && g.beta.length ? await placeCode(this.generator.model, g.request.decoder, g.request.action, g.beta).catch(() => null) : null;
    if (!round()) return;
    this.probe.panels[index] = { digest: g ? digest(g.motion) : '', plausibility: placed?.plausibility ?? null };
    if ('segments' in (motion ?? {})) {
      const s = motion as SequenceMotion;
      const J = this.generator.model.skeleton.numJoints;
      this.probe.sequence = { segments: s.segments, root: Array.from({ length: s.frames * 3 }, (_, k) => s.joints[Math.floor(k / 3) * J * 3 + (k % 3)]!) };
    }
    this.showPlausibility();
  }

  private showPlausibility(): void {
    const s = this.state;
    const ratios = this.probe.panels.map((p) => p?.plausibility ?? null);
    const fmt = (r: number | null) => (r === null ? '–' : r.toFixed(2));
    const verdict = (r: number | null) => (r === null ? '' : r <= PLAUSIBILITY_BAR ? 'inside the data' : 'outside the data');
    if (s.view === 'compare' && s.preset === 'blend') {
      this.blendNote.textContent = `Code plausibility (nearest training code ÷ its median at trained lengths; ≤ ${PLAUSIBILITY_BAR} is inside the data), t = 0 → 1: ${ratios.map(fmt).join(' · ')}`;
    } else if (s.view === 'single' && s.blend) {
      this.blendNote.textContent = `Code plausibility ${fmt(ratios[0] ?? null)}: ${verdict(ratios[0] ?? null)} (≤ ${PLAUSIBILITY_BAR}; nearest training code ÷ its median at trained lengths).`;
    } else this.blendNote.textContent = '';
  }

  /** After a round in the map view: the map of (decoder, action, length), and the motion's code marked. */
  async afterRound(state: AppState, motion: GeneratedMotion | null): Promise<void> {
    if (state.view !== 'map') return;
    const key = `${state.decoder}|${state.action}|${state.length}`;
    const p = this.probe.map;
    try {
      if (key !== this.mapKey) {
        this.mapKey = key;
        const picture = await mapPicture(this.generator.model, state.decoder, state.action, state.length);
        const label = this.generator.model.manifest.actions.find((a) => a.name === state.action)?.label ?? state.action;
        this.map.show(picture, label);
        Object.assign(p, { state: 'ready', points: picture.points.length, notice: '' });
        if (state.real !== null && state.real !== undefined && state.real >= picture.points.length) {
          this.update({ real: null }); // produce() said why and played the plain draw
          return;
        }
      }
      const placed = motion && motion.beta.length ? await placeCode(this.generator.model, state.decoder, state.action, motion.beta) : null;
      p.code = placed?.point ?? null;
      p.requested = state.point ?? null;
      this.map.mark({ code: p.code, requested: p.requested, sequence: state.real ?? null });
    } catch (err) {
      this.mapKey = '';
      if (!(err instanceof MapUnavailableError)) throw err;
      this.map.showUnavailable(err.message);
      Object.assign(p, { state: 'unavailable', points: 0, code: null, requested: null, notice: err.message });
    }
  }
}

/** The seam blend's length, for the sequence group's hint. */
export const SEAM_FRAMES = SEAM_BLEND_FRAMES;
