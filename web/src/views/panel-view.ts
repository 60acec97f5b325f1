/**
 * Panels on one canvas: each panel is an HTML cell (its label, its status) over a scissored viewport where
 * its own figure is drawn from the shared camera at the shared clock's time. Single, compare and gallery
 * views are this with 1, 2–6 or one-per-action cells.
 */
import { Vector3, type Scene, type WebGLRenderer } from 'three';
import { downloadClip, saveBlob, type DownloadFormat } from '../export/download';
import type { GeneratedMotion, Motion } from '../generator/motion-generator';
import { footSkating, legsOf, lockFeet, type Leg, type LockedPoses } from '../kinematics/foot-lock';
import type { Skeleton } from '../kinematics/skeleton';
import { durationOf, poseAt } from '../player/interpolate';
import type { CameraRig } from '../scene/camera-rig';
import type { Retargeter } from '../retarget/retarget';
import type { Character } from '../scene/load-character';
import { PanelFigure, type FigureMode } from '../scene/figure';
import { FootContacts } from '../scene/foot-contacts';
import { RootTrail } from '../scene/root-trail';

export type ViewMode = 'single' | 'compare' | 'gallery';
/** Generated motions drawn as decoded ('raw') or after the foot-locking clean-up ('clean'). */
export type FeetMode = 'clean' | 'raw';

export interface PanelSpec {
  title: string;
  details: string;
  kind: 'generated' | 'real';
}

interface Panel {
  spec: PanelSpec;
  el: HTMLElement;
  status: HTMLElement;
  figure: PanelFigure;
  trail: RootTrail;
  motion: Motion | null;
  /** What is drawn: the motion, or its feet-locked copy. */
  shown: Motion | null;
  /** [T, legs] planted flags of the motion (null: no feet to judge). */
  planted: Uint8Array | null;
  contacts: FootContacts;
  skate: HTMLElement;
  pose: Float32Array;
  /** Points of `pose` last drawn (joints, plus end sites when the motion has them). */
  drawn: number;
  ax: number;
  az: number;
}

export class PanelView {
  private panels: Panel[] = [];
  private readonly numPoints: number;
  private figureMode: FigureMode = 'sticks';
  private feetMode: FeetMode = 'clean';
  private readonly legs: Leg[];
  private readonly locked = new WeakMap<Motion, LockedPoses>();
  private character: { character: Character; retargeter: Retargeter } | null = null;

  constructor(
    private readonly renderer: WebGLRenderer,
    private readonly scene: Scene,
    private readonly rig: CameraRig,
    private readonly overlay: HTMLElement,
    private readonly skeleton: Skeleton,
    onScroll: () => void,
  ) {
    this.numPoints = skeleton.numJoints + skeleton.endSites.length;
    this.legs = legsOf(skeleton);
    // The gallery scrolls: its wheel events are for the page, not for OrbitControls' zoom.
    overlay.addEventListener('wheel', (e) => this.overlay.dataset['mode'] === 'gallery' && e.stopPropagation());
    overlay.addEventListener('scroll', onScroll, { passive: true });
  }

  get count(): number {
    return this.panels.length;
  }

  /** Rebuilds the cells; `onOpen` makes cells clickable (the gallery). */
  layout(mode: ViewMode, specs: PanelSpec[], onOpen?: (index: number) => void): void {
    for (const p of this.panels) {
      this.scene.remove(p.figure, p.trail, p.contacts);
      p.figure.dispose();
      p.contacts.dispose();
      p.trail.geometry.dispose();
    }
    this.overlay.replaceChildren();
    this.overlay.dataset['mode'] = mode;
    this.overlay.dataset['count'] = String(specs.length);
    this.panels = specs.map((spec, i) => {
      const el = document.createElement(onOpen ? 'button' : 'div');
      el.className = 'panel';
      el.dataset['kind'] = spec.kind;
      el.dataset['index'] = String(i);
      if (onOpen) {
        (el as HTMLButtonElement).type = 'button';
        el.setAttribute('aria-label', `Open ${spec.title}`);
        el.addEventListener('click', () => onOpen(i));
        // A cell is a button, not an orbit handle: keep OrbitControls from capturing the pointer.
        el.addEventListener('pointerdown', (e) => e.stopPropagation());
      } else {
        el.setAttribute('role', 'img');
        el.setAttribute('aria-label', `${spec.title}, ${spec.details}`);
      }
      const label = document.createElement('div');
      label.className = 'panel-label';
      label.innerHTML = '<span class="panel-title"></span><span class="panel-details"></span>';
      label.querySelector('.panel-title')!.textContent = spec.title;
      label.querySelector('.panel-details')!.textContent = spec.details;
      const status = document.createElement('div');
      status.className = 'panel-status';
      status.textContent = 'Generating…';
      const skate = document.createElement('div');
      skate.className = 'panel-skate';
      skate.title = 'Mean horizontal speed of the feet while they touch the floor (the evaluation\'s foot skating)';
      el.append(label, status, skate);
      this.overlay.append(el);
      const figure = new PanelFigure(this.skeleton, this.figureMode);
      if (this.character) figure.setCharacter(this.character.character, this.character.retargeter);
      const trail = new RootTrail();
      const contacts = new FootContacts(this.legs);
      figure.visible = trail.visible = contacts.visible = false;
      this.scene.add(figure, trail, contacts);
      return { spec, el, status, figure, trail, motion: null, shown: null, planted: null, contacts, skate, pose: new Float32Array(this.numPoints * 3), drawn: 0, ax: 0, az: 0 };
    });
    // Compile the figures' shaders now, while motions are still being generated, not at their first frame.
    this.renderer.compile(this.scene, this.rig.camera);
  }

  /** Generated motions as decoded or with their feet locked, in every panel. */
  setFeet(mode: FeetMode): void {
    if (mode === this.feetMode) return;
    this.feetMode = mode;
    for (const p of this.panels) if (p.motion) this.show(p);
  }

  /** Each panel's drawn foot points (world, [F·3]) as last drawn, and which of its feet are lit as planted. */
  feet(): ({ points: number[]; planted: boolean[]; skate: string } | null)[] {
    return this.panels.map((p) => {
      if (!p.motion || !p.drawn) return null;
      const points = this.legs.flatMap((l) => l.feet.flatMap((f) => (f < p.drawn ? Array.from(p.pose.subarray(f * 3, f * 3 + 3)) : [])));
      return { points, planted: p.contacts.lit(), skate: p.skate.textContent ?? '' };
    });
  }

  private lockedPoses(motion: Motion): LockedPoses | null {
    const E = this.skeleton.endSites.length;
    if (!this.legs.length || (E > 0 && motion.endSites.length !== motion.frames * E * 3)) return null;
    let l = this.locked.get(motion);
    if (!l) {
      l = lockFeet(this.skeleton, motion.joints, motion.endSites, motion.frames, motion.fps);
      this.locked.set(motion, l);
    }
    return l;
  }

  /** Chooses what the panel draws and its skate figure; real samples are always shown as captured. */
  private show(p: Panel): void {
    const motion = p.motion!;
    const locked = this.lockedPoses(motion);
    const clean = locked && this.feetMode === 'clean' && p.spec.kind === 'generated';
    p.shown = clean ? { ...motion, joints: locked.joints, endSites: locked.endSites } : motion;
    p.planted = locked?.planted ?? null;
    const skate = locked ? footSkating(this.skeleton, p.shown.joints, p.shown.endSites, p.shown.frames, p.shown.fps) : null;
    p.skate.textContent = skate === null ? '' : `feet skate ${skate.toFixed(2)} m/s${clean ? ' (locked)' : ''}`;
  }

  /** Body, sticks or both in every panel; shaders for a new mode are compiled at once. */
  setFigure(mode: FigureMode): void {
    if (mode === this.figureMode) return;
    this.figureMode = mode;
    for (const p of this.panels) p.figure.setMode(mode);
    if (this.panels.length) this.renderer.compile(this.scene, this.rig.camera);
  }

  /** The user's character in every panel in place of the body (null: the body again). */
  setCharacter(character: Character | null, retargeter: Retargeter | null): void {
    this.character = character && retargeter ? { character, retargeter } : null;
    for (const [i, p] of this.panels.entries()) {
      p.figure.setCharacter(character, retargeter);
      if (p.motion) this.setMotion(i, p.motion); // its download bar gains (or loses) the character button
    }
    if (this.panels.length) this.renderer.compile(this.scene, this.rig.camera);
  }

  /** Each panel's character bones as last drawn (by role) and the source pose points they were posed from. */
  characterPoses(): ({ bones: Record<string, number[]>; source: number[] } | null)[] {
    return this.panels.map((p) => {
      const bones = p.motion && p.drawn ? p.figure.characterBones() : null;
      return bones ? { bones, source: Array.from(p.pose.subarray(0, p.drawn * 3)) } : null;
    });
  }

  /**
   * Where each panel's figure is on the canvas (CSS pixels from the canvas's top left), from its current
   * pose projected through the camera it was drawn with; null for panels that show nothing.
   */
  figureBounds(): ({ x: number; y: number; w: number; h: number } | null)[] {
    const canvas = this.renderer.domElement.getBoundingClientRect();
    const v = new Vector3();
    return this.panels.map((p) => {
      if (!p.motion || !p.drawn) return null;
      const cell = p.el.getBoundingClientRect();
      let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
      const zoom = this.overlay.dataset['mode'] === 'gallery' ? 0.72 : 1;
      this.rig.withOffset(p.ax, p.az, cell.width / cell.height, () => {
        this.rig.camera.updateMatrixWorld();
        for (let i = 0; i < p.drawn; i++) {
          v.fromArray(p.pose, i * 3).project(this.rig.camera);
          const sx = cell.left - canvas.left + ((v.x + 1) / 2) * cell.width;
          const sy = cell.top - canvas.top + ((1 - v.y) / 2) * cell.height;
          [x0, y0, x1, y1] = [Math.min(x0, sx), Math.min(y0, sy), Math.max(x1, sx), Math.max(y1, sy)];
        }
      }, zoom);
      return { x: x0, y: y0, w: x1 - x0, h: y1 - y0 };
    });
  }

  setMotion(index: number, motion: Motion): void {
    const p = this.panels[index];
    if (!p) return;
    p.motion = motion;
    this.show(p);
    p.trail.setPath(motion.joints, motion.frames, this.skeleton.numJoints);
    p.status.textContent = '';
    p.el.dataset['state'] = 'ready';
    p.el.querySelector('.panel-download')?.remove();
    // Generated motions carry their rotations; real samples are joint positions only (nothing to export).
    if ('motion' in motion && p.el.tagName !== 'BUTTON') p.el.append(this.downloadBar(motion as GeneratedMotion, p.status));
  }

  private downloadBar(motion: GeneratedMotion, status: HTMLElement): HTMLElement {
    const { action, length, seed, decoder } = motion.request;
    const clip = { skeleton: this.skeleton, motion: motion.motion, frames: motion.frames, fps: motion.fps, name: `${action}-${length}f-seed${seed}-${decoder}` };
    const bar = document.createElement('div');
    bar.className = 'panel-download';
    bar.append(document.createTextNode('Download'));
    for (const [format, label] of [['bvh', 'BVH'], ['glb', '.glb']] as [DownloadFormat, string][]) {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = label;
      b.dataset['format'] = format;
      b.title = `Save this motion (${clip.name}) as ${format === 'bvh' ? 'BVH' : 'a glTF binary with an animated armature'}`;
      b.addEventListener('pointerdown', (e) => e.stopPropagation()); // a button, not an orbit handle
      b.addEventListener('click', () => {
        b.disabled = true;
        downloadClip(clip, format)
          .catch((err: unknown) => { status.textContent = `Download failed: ${err instanceof Error ? err.message : String(err)}`; })
          .finally(() => { b.disabled = false; });
      });
      bar.append(b);
    }
    if (this.character) bar.append(this.characterButton(this.character.character, motion, clip.name, status));
    return bar;
  }

  /** Saves the motion retargeted onto the user's character as a skinned .glb. */
  private characterButton(character: Character, motion: Motion, name: string, status: HTMLElement): HTMLButtonElement {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = 'character .glb';
    b.dataset['format'] = 'character-glb';
    const file = `${name}-${character.name.replace(/\.[^.]+$/, '')}.glb`;
    b.title = `Save this motion on ${character.name} as a skinned glTF binary (${file})`;
    b.addEventListener('pointerdown', (e) => e.stopPropagation());
    b.addEventListener('click', () => {
      b.disabled = true;
      import('../export/character-glb')
        .then(async ({ characterToGlb }) => saveBlob(new Blob([await characterToGlb(character, this.skeleton, motion, name)], { type: 'model/gltf-binary' }), file))
        .catch((err: unknown) => { status.textContent = `Download failed: ${err instanceof Error ? err.message : String(err)}`; })
        .finally(() => { b.disabled = false; });
    });
    return b;
  }

  setFailed(index: number, message: string): void {
    const p = this.panels[index];
    if (!p) return;
    p.motion = p.shown = p.planted = null;
    p.skate.textContent = '';
    p.el.querySelector('.panel-download')?.remove();
    p.status.textContent = message;
    p.el.dataset['state'] = 'failed';
  }

  /** Updates one cell's label (same layout, new content). */
  setLabel(index: number, spec: PanelSpec): void {
    const p = this.panels[index];
    if (!p) return;
    p.spec = spec;
    p.el.querySelector('.panel-title')!.textContent = spec.title;
    p.el.querySelector('.panel-details')!.textContent = spec.details;
    if (p.el.tagName === 'BUTTON') p.el.setAttribute('aria-label', `Open ${spec.title}`);
    else p.el.setAttribute('aria-label', `${spec.title}, ${spec.details}`);
  }

  motions(): (Motion | null)[] {
    return this.panels.map((p) => p.motion);
  }

  /** Frames of the longest motion shown (one pass of a recording). */
  frameCount(): number {
    return Math.max(0, ...this.panels.map((p) => p.motion?.frames ?? 0));
  }

  /** Each panel's label and where its cell is on the canvas (CSS px), for burning the labels into a video. */
  captions(): { title: string; details: string; x: number; y: number; w: number; h: number }[] {
    const canvas = this.renderer.domElement.getBoundingClientRect();
    return this.panels.map((p) => {
      const r = p.el.getBoundingClientRect();
      return { title: p.spec.title, details: p.spec.details, x: r.left - canvas.left, y: r.top - canvas.top, w: r.width, h: r.height };
    });
  }

  /** Seconds of the longest motion shown. */
  duration(): number {
    return Math.max(0, ...this.panels.map((p) => (p.motion ? durationOf(p.motion) : 0)));
  }

  /** Draws every visible panel at `seconds`; dt (s) smooths the follow camera. */
  render(seconds: number, dt: number, showTrail: boolean): void {
    const r = this.renderer;
    const canvas = r.domElement.getBoundingClientRect();
    r.setViewport(0, 0, canvas.width, canvas.height);
    r.setScissor(0, 0, canvas.width, canvas.height);
    r.clear();
    const gallery = this.overlay.dataset['mode'] === 'gallery';
    const follow = this.rig.follow || gallery;
    const zoom = gallery ? 0.72 : 1; // small cells: come closer
    const smoothing = 1 - Math.exp(-dt * 5);
    for (const p of this.panels) {
      const cell = p.el.getBoundingClientRect();
      const x = cell.left - canvas.left;
      const y = canvas.bottom - cell.bottom;
      if (cell.width < 2 || cell.height < 2 || x >= canvas.width || y >= canvas.height || x + cell.width <= 0 || y + cell.height <= 0) continue;
      let rx = 0, rz = 0;
      if (p.shown) {
        const withEnds = poseAt(p.shown, seconds, this.skeleton.numJoints, this.skeleton.endSites.length, p.pose);
        p.figure.update(p.pose, withEnds);
        p.drawn = withEnds ? this.numPoints : this.skeleton.numJoints;
        p.figure.visible = true;
        const frame = Math.min(p.shown.frames - 1, Math.max(0, Math.round(seconds * p.shown.fps)));
        const L = this.legs.length;
        p.contacts.update(p.pose, p.planted && withEnds === this.skeleton.endSites.length > 0 ? p.planted.subarray(frame * L, frame * L + L) : null);
        p.contacts.visible = true;
        p.trail.visible = showTrail;
        rx = p.pose[0]!;
        rz = p.pose[2]!;
      }
      const [tx, tz] = follow ? [rx, rz] : [0, 0];
      // Jump instead of gliding when the target moved far (a loop restart or a new motion).
      if (Math.hypot(tx - p.ax, tz - p.az) > 1.5) [p.ax, p.az] = [tx, tz];
      else {
        p.ax += (tx - p.ax) * smoothing;
        p.az += (tz - p.az) * smoothing;
      }
      r.setViewport(x, y, cell.width, cell.height);
      r.setScissor(x, y, cell.width, cell.height);
      this.rig.withOffset(p.ax, p.az, cell.width / cell.height, () => r.render(this.scene, this.rig.camera), zoom);
      p.figure.visible = false;
      p.trail.visible = false;
      p.contacts.visible = false;
    }
  }
}
