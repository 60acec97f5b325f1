/**
 * The one controls panel: action, length, seed (+ new sample), decoder, view, compare preset. It reads and
 * writes AppState only; the app decides what to generate.
 */
import type { ActionInfo, DecoderInfo } from '../manifest/schema';
import { PRESET_LABELS } from '../views/presets';
import { byId, el } from './dom';
import { FIGURES, MAX_PANELS, MAX_SEED, MIN_PANELS, PRESETS, VIEWS } from './url-state';
import type { AppState, Figure, Preset, View } from './url-state';

export type StateChange = (change: Partial<AppState>, opts?: { debounce?: boolean }) => void;

export interface Availability {
  /** Decoders whose ONNX could not be loaded. */
  decoders: ReadonlySet<string>;
  /** "decoder/action" pairs whose GMM could not be loaded. */
  gmms: ReadonlySet<string>;
}

export const secondsLabel = (frames: number, fps: number) => `${frames} frames · ${(frames / fps).toFixed(2)} s`;

export class Controls {
  private readonly action = byId<HTMLSelectElement>('action');
  private readonly length = byId<HTMLInputElement>('length');
  private readonly lengthOut = byId<HTMLOutputElement>('length-out');
  private readonly seed = byId<HTMLInputElement>('seed');
  private readonly panels = byId<HTMLInputElement>('panels');
  private readonly decoders: HTMLInputElement[] = [];
  private readonly presets: HTMLButtonElement[] = [];
  private readonly tabs = [...document.querySelectorAll<HTMLButtonElement>('.view-tab')];
  private readonly figures = [...document.querySelectorAll<HTMLInputElement>('#figures input')];
  private readonly cleanFeet = byId<HTMLInputElement>('clean-feet');
  private state!: AppState;

  constructor(
    private readonly actions: ActionInfo[],
    decoders: DecoderInfo[],
    private readonly fps: number,
    private readonly change: StateChange,
    hasRealSamples: boolean,
  ) {
    for (const a of actions) this.action.append(new Option(a.label, a.name));
    this.action.addEventListener('change', () => {
      const a = this.actionInfo(this.action.value);
      const length = Math.min(a.max_length, Math.max(a.min_length, this.state.length));
      this.change({ action: a.name, length });
    });

    this.length.addEventListener('input', () => {
      const n = Number(this.length.value);
      this.lengthOut.textContent = secondsLabel(n, this.fps);
      this.change({ length: n }, { debounce: true });
    });

    const commitSeed = (debounce: boolean) => {
      const v = this.seed.value.trim();
      if (/^\d+$/.test(v) && Number(v) <= MAX_SEED) this.change({ seed: Number(v) }, { debounce });
      else if (!debounce) this.seed.value = String(this.state.seed);
    };
    this.seed.addEventListener('input', () => commitSeed(true));
    this.seed.addEventListener('change', () => commitSeed(false));
    byId('new-sample').addEventListener('click', () => this.change({ seed: (this.state.seed + 1) % (MAX_SEED + 1) }));

    const group = byId('decoders');
    for (const d of decoders) {
      const label = el('label');
      const input = el('input');
      input.type = 'radio';
      input.name = 'decoder';
      input.value = d.id;
      input.addEventListener('change', () => input.checked && this.change({ decoder: d.id }));
      label.append(input, document.createTextNode(d.label));
      group.append(label);
      this.decoders.push(input);
    }
    if (decoders.length < 2) byId('decoder-group').hidden = decoders.length === 0;

    const presetRoot = byId('presets');
    for (const p of PRESETS) {
      const b = el('button', 'preset', PRESET_LABELS[p]);
      b.type = 'button';
      b.dataset['preset'] = p;
      b.addEventListener('click', () => this.change({ view: 'compare', preset: p as Preset }));
      // Presets the shipped model cannot fill are shown but disabled, with the reason.
      const missing = p === 'decoders' && decoders.length < 2 ? 'Needs two shipped decoders' : p === 'real' && !hasRealSamples ? 'No real sequences are shipped with this model' : p === 'actor' && !decoders.some((d) => d.architecture === 'actor') ? 'No ACTOR decoder is shipped with this model (inrmotion export --actor-run)' : '';
      if (missing) {
        b.disabled = true;
        b.title = missing;
      }
      presetRoot.append(b);
      this.presets.push(b);
    }
    this.panels.min = String(MIN_PANELS);
    this.panels.max = String(MAX_PANELS);
    this.panels.addEventListener('change', () => {
      const n = Math.round(Number(this.panels.value));
      if (n >= MIN_PANELS && n <= MAX_PANELS) this.change({ panels: n, preset: 'seeds' });
      else this.panels.value = String(this.state.panels);
    });

    for (const f of this.figures) {
      f.addEventListener('change', () => f.checked && (FIGURES as readonly string[]).includes(f.value) && this.change({ figure: f.value as Figure }));
    }

    this.cleanFeet.addEventListener('change', () => this.change({ feet: this.cleanFeet.checked ? 'clean' : 'raw' }));

    for (const tab of this.tabs) {
      tab.addEventListener('click', () => {
        const v = tab.dataset['view'];
        if ((VIEWS as readonly string[]).includes(v ?? '')) this.change({ view: v as View });
      });
    }
  }

  private actionInfo(name: string): ActionInfo {
    return this.actions.find((a) => a.name === name) ?? this.actions[0]!;
  }

  render(state: AppState, avail: Availability): void {
    this.state = state;
    const a = this.actionInfo(state.action);
    this.action.value = state.action;
    for (const opt of this.action.options) {
      const broken = avail.gmms.has(`${state.decoder}/${opt.value}`);
      opt.textContent = this.actionInfo(opt.value).label + (broken ? ' (unavailable)' : '');
    }
    this.length.min = String(a.min_length);
    this.length.max = String(a.max_length);
    this.length.value = String(state.length);
    this.length.setAttribute('aria-valuetext', secondsLabel(state.length, this.fps));
    this.lengthOut.textContent = secondsLabel(state.length, this.fps);
    byId('length-min').textContent = `${a.min_length}`;
    byId('length-max').textContent = `${a.max_length} frames`;
    if (document.activeElement !== this.seed) this.seed.value = String(state.seed);
    for (const d of this.decoders) {
      d.checked = d.value === state.decoder;
      d.disabled = avail.decoders.has(d.value);
      d.parentElement!.title = d.disabled ? 'This decoder could not be loaded (see the error above)' : '';
    }
    for (const b of this.presets) b.setAttribute('aria-pressed', String(state.view === 'compare' && b.dataset['preset'] === state.preset));
    this.panels.value = String(state.panels);
    for (const f of this.figures) f.checked = f.value === state.figure;
    this.cleanFeet.checked = state.feet === 'clean';
    for (const t of this.tabs) t.setAttribute('aria-pressed', String(t.dataset['view'] === state.view));
    document.body.dataset['view'] = state.view;
  }
}
