/**
 * The app: state (from the URL) → what each view shows → MotionGenerator → panels on the shared clock.
 * Every failure lands in the error panel or a notice; nothing is left to throw into the console.
 */
import type { WebGLRenderer } from 'three';
import { ImpossibleMotionError } from '../generator/motion-generator';
import type { GeneratedMotion, Motion, MotionGenerator } from '../generator/motion-generator';
import { ArtifactError } from '../manifest/errors';
import type { Manifest } from '../manifest/schema';
import { Clock } from '../player/clock';
import { sampleCode } from '../sampler/sample';
import { CameraRig } from '../scene/camera-rig';
import { createStage } from '../scene/stage';
import { Controls } from '../ui/controls';
import type { Availability } from '../ui/controls';
import { byId } from '../ui/dom';
import type { ErrorPanel } from '../ui/error-panel';
import { bindKeyboard } from '../ui/keyboard';
import type { Notices } from '../ui/notices';
import { PlaybackBar } from '../ui/playback';
import { resolveState, serialiseState } from '../ui/url-state';
import type { AppState } from '../ui/url-state';
import { PanelView } from '../views/panel-view';
import type { PanelSpec } from '../views/panel-view';
import { panelsFor } from '../views/presets';
import type { PanelRequest } from '../views/presets';
import { FrameStats, startLoop } from './animate';
import { installProbe } from './probe';
import { ViewRecorder } from './record-view';
import { VideoControls } from '../ui/video-controls';
import { CharacterControls } from '../ui/character-controls';
import type { Probe } from './probe';
import { Explore } from './explore';

const DEBOUNCE_MS = 120;

export class App {
  private state: AppState;
  private readonly manifest: Manifest;
  private readonly clock = new Clock();
  private readonly rig: CameraRig;
  private readonly view: PanelView;
  private readonly controls: Controls;
  private readonly playback: PlaybackBar;
  private readonly stats = new FrameStats();
  private readonly recorder: ViewRecorder;
  private readonly probe: Probe;
  private readonly brokenDecoders = new Set<string>();
  private readonly brokenGmms = new Set<string>();
  private readonly explore: Explore;
  private layoutKey = '';
  private round = 0;
  private timer: ReturnType<typeof setTimeout> | undefined;
  /** The length slider's live rounds (regenerateLive): the next frame's callback, the round in flight, a newer value. */
  private liveFrame = 0;
  private liveRound: Promise<void> | null = null;
  private livePending = false;
  private dirty = true;
  private showTrail = false;
  private characterControls: CharacterControls;

  constructor(
    private readonly generator: MotionGenerator,
    private readonly renderer: WebGLRenderer,
    private readonly notices: Notices,
    private readonly errors: ErrorPanel,
    private readonly extraQuery: string,
    private readonly loadStart: number,
  ) {
    this.manifest = generator.model.manifest;
    const resolved = resolveState(location.search, { actions: this.manifest.actions, decoders: this.manifest.decoders.map((d) => d.id) });
    this.state = resolved.state;
    resolved.notices.forEach((n) => notices.show(n));

    const viewport = byId('viewport');
    this.rig = new CameraRig(viewport);
    this.rig.controls.addEventListener('change', () => (this.dirty = true));
    this.view = new PanelView(renderer, createStage(), this.rig, byId('panels-overlay'), generator.model.skeleton, () => this.invalidate());
    this.view.setFigure(this.state.figure);
    this.view.setFeet(this.state.feet);
    this.recorder = new ViewRecorder(renderer, this.view, () => generator.model.fps);
    new VideoControls((repeats, signal, onProgress) => this.record(repeats, signal, onProgress));
    this.characterControls = new CharacterControls((files) => void this.loadCharacter(files), () => this.setCharacter(null));
    this.explore = new Explore(generator, notices, (c, o) => this.update(c, o?.debounce ?? false));
    this.controls = new Controls(this.manifest.actions, this.manifest.decoders, generator.model.fps, (c, o) => this.update(c, o?.debounce ?? false), Boolean(this.manifest.real_samples));
    this.playback = new PlaybackBar(this.clock);
    this.clock.fps = generator.model.fps;
    this.clock.onChange(() => (this.dirty = true));
    bindKeyboard(this.clock);
    this.bindDisplay();

    const clock = this.clock;
    this.probe = installProbe({
      ready: false, generations: 0, state: this.state, lastInferenceMs: null, panels: [], loadMs: null, readyAt: null,
      get time() { return clock.time; },
      get playing() { return clock.playing; },
      frameTimes: () => this.stats.values(),
      resetFrameTimes: () => this.stats.reset(),
      benchDecode: (d, f, n) => this.benchDecode(d, f, n),
      benchSample: (d, a, l, n) => this.benchSample(d, a, l, n),
      decodedJoints: (r) => this.generator.generate(r).then((m) => Array.from(m.joints)),
      figureBounds: () => this.view.figureBounds(),
      characterPoses: () => this.view.characterPoses(),
      feet: () => this.view.feet(),
    });
    this.probe.explore = this.explore.probe;
    this.controls.render(this.state, this.availability());
    this.explore.render(this.state);
    this.writeUrl();
    startLoop((dt) => this.frame(dt), this.stats);
    this.regenerateNow();
  }

  private availability(): Availability {
    return { decoders: this.brokenDecoders, gmms: this.brokenGmms };
  }

  private bindDisplay(): void {
    const follow = byId<HTMLInputElement>('follow');
    const trail = byId<HTMLInputElement>('trail');
    follow.addEventListener('change', () => {
      this.rig.follow = follow.checked;
      this.dirty = true;
    });
    trail.addEventListener('change', () => {
      this.showTrail = trail.checked;
      this.dirty = true;
    });
    this.rig.follow = follow.checked;
    this.showTrail = trail.checked;
    byId('reset-camera').addEventListener('click', () => {
      this.rig.reset();
      this.dirty = true;
    });
    byId('copy-link').addEventListener('click', () => {
      const url = location.href;
      navigator.clipboard?.writeText(url).then(
        () => this.notices.show('Link copied to the clipboard.'),
        () => this.notices.show(`Copy this link to share the motion: ${url}`),
      ) ?? this.notices.show(`Copy this link to share the motion: ${url}`);
    });
  }

  /** A state change from the controls; regenerates at once or after a short pause (sliders, typing). */
  private update(change: Partial<AppState>, debounce: boolean): void {
    change = this.explore.adjust(this.state, change);
    this.state = { ...this.state, ...change };
    this.controls.render(this.state, this.availability());
    this.explore.render(this.state);
    this.writeUrl();
    if (change.figure || change.feet) {
      if (change.figure) this.view.setFigure(change.figure);
      if (change.feet) this.view.setFeet(change.feet);
      this.dirty = true;
      if (Object.keys(change).every((k) => k === 'figure' || k === 'feet')) return; // display only: the motions stay
    }
    clearTimeout(this.timer);
    if (debounce && Object.keys(change).length === 1 && 'length' in change) this.regenerateLive();
    else if (debounce) this.timer = setTimeout(() => this.regenerateNow(), DEBOUNCE_MS);
    else this.regenerateNow();
  }

  /**
   * While the length slider is dragged: a round at the next animation frame, never two rounds at once, the newest
   * value wins (a value that arrives during a round is taken up by the round after it; values in between are skipped).
   */
  private regenerateLive(): void {
    this.livePending = true;
    if (this.liveFrame !== 0 || this.liveRound) return;
    this.liveFrame = requestAnimationFrame(() => {
      this.liveFrame = 0;
      this.livePending = false;
      this.liveRound = this.regenerate(true)
        .catch((err: unknown) => this.errors.report(err))
        .finally(() => {
          this.liveRound = null;
          if (this.livePending) this.regenerateLive();
        });
    });
  }

  /** Failures inside a round are handled per panel; anything else still lands in the error panel. */
  private regenerateNow(): void {
    this.regenerate().catch((err: unknown) => this.errors.report(err));
  }

  private writeUrl(): void {
    history.replaceState(null, '', `?${serialiseState(this.state)}${this.extraQuery}`);
    this.probe.state = { ...this.state };
  }

  private specOf(req: PanelRequest): PanelSpec {
    const label = (name: string) => this.manifest.actions.find((a) => a.name === name)?.label ?? name;
    if (req.kind === 'real') return { kind: 'real', title: label(req.action), details: 'real training sequence' };
    const decoderLabel = (id: string) => this.manifest.decoders.find((d) => d.id === id)?.label ?? id;
    if (req.kind === 'sequence') return { kind: 'generated', title: req.segments.map((s) => label(s.action)).join(' → '), details: `${req.segments.map((s) => s.length).join(' + ')} frames · ${decoderLabel(req.decoder)}` };
    const r = req.request;
    const dec = decoderLabel(r.decoder);
    return { kind: 'generated', title: label(r.action), details: this.explore.describe(r) ?? `${r.length} frames · ${dec} · seed ${r.seed}` };
  }

  /** `live`: a length-slider round, which keeps the clock's time instead of starting the motions over. */
  private async regenerate(live = false): Promise<void> {
    const round = ++this.round;
    const state = this.state;
    const requests = panelsFor(state, this.manifest);
    const specs = requests.map((r) => this.specOf(r));
    const key = `${state.view}|${specs.map((s) => s.kind).join(',')}`;
    if (key !== this.layoutKey) {
      this.layoutKey = key;
      this.view.layout(state.view === 'compare' || state.view === 'gallery' ? state.view : 'single', specs, state.view === 'gallery' ? (i) => this.openFromGallery(i) : undefined);
    }
    this.generator.prefetch(requests.flatMap((r) => (r.kind === 'generated' ? [r.request] : [])));
    const perf = byId('perf');
    perf.dataset['busy'] = 'true';
    const probes: Probe['panels'] = [];
    let lastGenerated: GeneratedMotion | null = null;
    // Every panel's motion is asked for at once, so the decoder can run panels of one length as one batch.
    const produced = requests.map((r) => this.produce(r));
    produced.forEach((p) => p.catch(() => undefined)); // a superseded round leaves its later panels unawaited
    for (let i = 0; i < requests.length; i++) {
      const req = requests[i]!;
      this.view.setLabel(i, specs[i]!);
      try {
        const motion = await produced[i]!;
        if (round !== this.round) return; // a newer state took over
        if (!motion) {
          this.view.setFailed(i, 'No real sequence of this action is shipped.');
          continue;
        }
        this.view.setMotion(i, motion);
        const spec = specs[i]!;
        if ('request' in motion) {
          lastGenerated = motion as GeneratedMotion;
        } else if (req.kind === 'real') {
          spec.details = `${motion.frames} frames · real · ${describeSource((motion as Motion & { source: string }).source)}`;
        }
        this.view.setLabel(i, spec);
        await this.explore.afterPanel(i, motion, () => round === this.round);
        const J = this.generator.model.skeleton.numJoints;
        probes.push({ ...spec, frames: motion.frames, fps: motion.fps, firstFrame: Array.from(motion.joints.subarray(0, J * 3)) });
      } catch (err) {
        if (round !== this.round) return;
        this.view.setFailed(i, err instanceof ImpossibleMotionError ? 'Not drawn: the motion came out non-finite — see the notice above.' : 'Could not be generated — see the error above.');
        probes.push({ ...specs[i]!, frames: 0, fps: 0, firstFrame: [] });
        this.handleFailure(err, req);
      }
      if (i === 0 || i === requests.length - 1) {
        if (live) this.clock.setTimeline(this.view.duration(), this.generator.model.fps);
        else this.restartClock();
      }
    }
    if (round !== this.round) return;
    perf.dataset['busy'] = 'false';
    if (lastGenerated) this.showPerf(lastGenerated);
    await this.explore.afterRound(state, lastGenerated);
    if (round !== this.round) return;
    this.probe.panels = probes;
    this.probe.generations++;
    if (!this.probe.ready && probes.some((p) => p.frames > 0)) {
      this.probe.ready = true;
      this.probe.loadMs = performance.now() - this.loadStart;
    }
    byId('loading').hidden = true;
  }

  private produce(req: PanelRequest): Promise<(Motion & object) | null> {
    if (req.kind === 'real') return this.generator.realMotion(req.action, req.length);
    const explored = this.explore.produce(req);
    if (explored) return explored;
    if (req.kind !== 'generated') throw new Error(`no producer for a ${req.kind} panel`);
    return this.generator.generate(req.request);
  }

  private restartClock(): void {
    this.clock.setTimeline(this.view.duration(), this.generator.model.fps);
    this.clock.seek(0);
  }

  /** Marks what failed as unavailable; switches to a working decoder when the chosen one is broken. */
  private handleFailure(err: unknown, req: PanelRequest): void {
    if (err instanceof ImpossibleMotionError) return this.notices.show(err.message);
    this.errors.report(err);
    if (!(err instanceof ArtifactError) || req.kind !== 'generated') return;
    const d = this.manifest.decoders.find((x) => x.id === req.request.decoder)!;
    if (err.file === this.generator.model.describe(d.onnx)) {
      this.brokenDecoders.add(d.id);
      const other = this.manifest.decoders.find((x) => !this.brokenDecoders.has(x.id));
      if (other && this.state.decoder === d.id) {
        this.notices.show(`The ${d.label} decoder could not be loaded; switched to ${other.label}.`);
        this.update({ decoder: other.id }, false);
        return;
      }
    } else {
      this.brokenGmms.add(`${d.id}/${req.request.action}`);
    }
    this.controls.render(this.state, this.availability());
  }

  private openFromGallery(index: number): void {
    const a = this.manifest.actions[index];
    if (a) this.update({ action: a.name, length: Math.min(a.max_length, Math.max(a.min_length, this.state.length)), view: 'single' }, false);
  }

  private showPerf(m: GeneratedMotion): void {
    const dec = this.manifest.decoders.find((d) => d.id === m.request.decoder)?.label ?? m.request.decoder;
    byId('perf').textContent = `${dec} · ${m.frames} frames · ${m.inferenceMs.toFixed(1)} ms`;
    this.probe.lastInferenceMs = m.inferenceMs;
  }

  /** A user's character, read here and retargeted in every panel; what it lacks is said in a notice. */
  private async loadCharacter(files: File[]): Promise<void> {
    const name = files.find((f) => /\.(glb|gltf|vrm)$/i.test(f.name))?.name ?? files[0]!.name;
    this.characterControls.loading(name);
    try {
      const [{ loadCharacter }, { Retargeter }] = await Promise.all([import('../scene/load-character'), import('../retarget/retarget')]);
      const c = await loadCharacter(files);
      this.setCharacter(c, new Retargeter(c.rig, this.generator.model.skeleton));
      this.characterControls.show(`${c.name}: ${c.rig.names.length} bones, ${c.rig.map.scheme} names${c.notice ? ' — some bones are missing (see the notice)' : ''}.`, 'ready');
      if (c.notice) this.notices.show(c.notice);
      if (this.state.figure === 'sticks') this.update({ figure: 'body' }, false);
    } catch (err) {
      this.characterControls.show(err instanceof Error ? err.message : String(err), 'failed');
    }
  }

  private setCharacter(c: import('../scene/load-character').Character | null, rt: import('../retarget/retarget').Retargeter | null = null): void {
    this.view.setCharacter(c, rt);
    if (!c) this.characterControls.show('', 'none');
    this.dirty = true;
  }

  private async record(repeats: number, signal: AbortSignal, onProgress: (done: number, total: number) => void): Promise<string> {
    const s = this.state;
    const name = `${s.view === 'single' ? s.action : s.view === 'compare' ? `compare-${s.preset}-${s.action}` : 'gallery'}-${s.length}f-seed${s.seed}-${s.decoder}`;
    try {
      const v = await this.recorder.record({ repeats, name, showTrail: this.showTrail, onProgress, signal });
      return `Saved ${v.name}: ${v.frames} frames, ${v.width}×${v.height}, ${v.codec === 'avc' ? 'H.264 MP4' : `${v.codec.toUpperCase()} WebM`}.`;
    } finally {
      this.dirty = true; // redraw the clock's frame
    }
  }

  private frame(dt: number): void {
    if (this.recorder.busy) return void this.playback.sync(); // the recording draws the frames
    this.clock.tick(dt);
    this.rig.update();
    if (this.clock.playing || this.dirty) {
      // Paused: no smoothing, so a frame step re-centres the follow camera at once.
      this.view.render(this.clock.time, this.clock.playing ? dt : Infinity, this.showTrail);
      this.dirty = this.rig.follow && this.clock.playing; // let the follow camera settle
    }
    this.playback.sync();
    // The first frame that shows a motion: what "cold load → first motion playing" measures.
    if (this.probe.ready && this.probe.readyAt === null) {
      this.probe.readyAt = performance.now();
      performance.mark('inr:first-frame');
    }
  }

  /** Called by the resize observer. */
  invalidate(): void {
    this.dirty = true;
  }

  private async benchDecode(decoder: string, frames: number, runs: number): Promise<number[]> {
    const session = await this.generator.prepare(decoder);
    const code = new Float32Array(session.shape.codeDim).fill(0.1);
    const out: number[] = [];
    for (let i = 0; i < runs; i++) out.push((await session.decode(code, frames)).inferenceMs);
    return out;
  }

  private async benchSample(decoder: string, action: string, length: number, runs: number): Promise<number> {
    const gmm = await this.generator.model.gmm(decoder, action);
    const t0 = performance.now();
    for (let i = 0; i < runs; i++) sampleCode(gmm, length, i);
    return (performance.now() - t0) / runs;
  }
}

/** "humanoid3d_run | window … | mirror" → "humanoid3d_run (augmented)": the clip, and whether it was altered. */
function describeSource(source: string): string {
  const [clip = '', ...steps] = source.split('|').map((x) => x.trim());
  const augmented = steps.some((s) => !/^real\b/.test(s));
  return augmented ? `${clip} (augmented)` : clip;
}
