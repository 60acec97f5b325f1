/**
 * window.inrMotion: a read-only view of what is on screen, for the e2e tests and the benchmark
 * (frame counts, first-frame joints, timings). It never drives the UI, so it cannot hide a UI bug.
 */
import type { AppState } from '../ui/url-state';

export interface PanelProbe {
  title: string;
  details: string;
  kind: 'generated' | 'real';
  frames: number;
  fps: number;
  /** Joint positions of frame 0, [J·3]. */
  firstFrame: number[];
}

export interface Probe {
  /** True once the first motion is on screen. */
  ready: boolean;
  /** Completed generation rounds (one per change of state). */
  generations: number;
  state: AppState | null;
  readonly time: number;
  readonly playing: boolean;
  lastInferenceMs: number | null;
  panels: PanelProbe[];
  /** JS milliseconds of the last animation frames. */
  frameTimes: () => number[];
  resetFrameTimes: () => void;
  /** Bench hooks: raw decoder and sampler timings (ms per call), outside the UI. */
  benchDecode: (decoder: string, frames: number, runs: number) => Promise<number[]>;
  benchSample: (decoder: string, action: string, length: number, runs: number) => Promise<number>;
  /** One motion generated as a panel would be, outside the UI: its joints [T·J·3] (the WebGPU parity spec). */
  decodedJoints: (request: { decoder: string; action: string; length: number; seed: number }) => Promise<number[]>;
  /** Each panel's figure on the canvas (CSS px from its top left), from the pose last drawn; null if none. */
  figureBounds: () => ({ x: number; y: number; w: number; h: number } | null)[];
  /** Each panel's user character as drawn: its mapped bones' world positions by role, and the source pose points. */
  characterPoses: () => ({ bones: Record<string, number[]>; source: number[] } | null)[];
  /** Each panel's drawn foot points [F·3] (world), which feet are lit as planted, and its skate figure text. */
  feet: () => ({ points: number[]; planted: boolean[]; skate: string } | null)[];
  /** The latent map, blends and sequences (app/explore.ts): what they show, for the e2e specs. */
  explore?: import('./explore').ExploreProbe;
  /** ms from the app's start to the first motion on screen. */
  loadMs: number | null;
  /** performance.now() (ms since navigation start) at the first animation frame that drew a motion. */
  readyAt: number | null;
}

declare global {
  interface Window {
    inrMotion?: Probe;
  }
}

export function installProbe(p: Probe): Probe {
  window.inrMotion = p;
  return p;
}
