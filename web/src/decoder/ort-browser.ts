/**
 * Which onnxruntime-web the page decodes with: the backend (?backend=webgpu where the browser has an adapter,
 * else WASM; backend.ts) and the threads (?threads=N). The app's decoders run in decode-worker.ts, which loads
 * the runtime itself (ort-load.ts); browserOrt() is the same runtime on the page's thread, for the benchmark.
 */
import { chooseBackend } from './backend';
import type { BackendChoice, GpuLike } from './backend';
import { loadOrt } from './ort-load';
import type { OrtModule } from './session';

let ready: Promise<OrtModule> | null = null;
let chosen: Promise<BackendChoice> | null = null;

/** The backend the page decodes with (and a notice when it is not the one asked for). */
export function runtimeBackend(): Promise<BackendChoice> {
  if (!chosen) {
    const gpu = (navigator as Navigator & { gpu?: GpuLike }).gpu;
    chosen = chooseBackend(new URLSearchParams(location.search).get('backend'), gpu);
  }
  return chosen;
}

/**
 * ORT threads asked for by ?threads=N (1 to 8) where the page is cross-origin isolated (SharedArrayBuffer), else 1
 * (docs/performance.md compares 1 and 2 per decoder).
 */
export function runtimeThreads(): number {
  const asked = Number(new URLSearchParams(location.search).get('threads'));
  return Number.isInteger(asked) && asked >= 1 && asked <= 8 && globalThis.crossOriginIsolated ? asked : 1;
}

/** onnxruntime-web on this thread (the benchmark's hooks; the app decodes in decode-worker.ts). */
export function browserOrt(): Promise<OrtModule> {
  if (!ready) ready = runtimeBackend().then(({ backend }) => loadOrt(backend, runtimeThreads()));
  return ready;
}
