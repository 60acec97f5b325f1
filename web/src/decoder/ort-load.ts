/**
 * onnxruntime-web for the thread that runs it (the page or decode-worker.ts): the runtime's .mjs and .wasm are
 * imported as URLs so Vite fingerprints them and ORT never loads the app bundle as its worker (NOTES.md);
 * `location` is the page's or the worker script's, both next to the assets.
 *
 * A one-node Identity model is loaded at once, so ORT streams and compiles its 15 MB of WASM while the model's
 * files are fetched and verified. The WebGPU build (backend.ts) has its own, larger WASM file.
 */
import * as ort from 'onnxruntime-web/wasm';
import wasmMjsUrl from 'onnxruntime-web/ort-wasm-simd-threaded.mjs?url';
import wasmUrl from 'onnxruntime-web/ort-wasm-simd-threaded.wasm?url';
import { base64ToBytes } from '../manifest/binary';
import type { Backend } from './backend';
import type { OrtModule } from './session';

/** onnx.helper.make_model(Identity x → y, float [1], opset 18, IR 9).SerializeToString(), 68 bytes. */
const IDENTITY_ONNX = 'CAk6OgoQCgF4EgF5IghJZGVudGl0eRIEd2FybVoPCgF4EgoKCAgBEgQKAggBYg8KAXkSCgoICAESBAoCCAFCBAoAEBI=';

/** ORT with `backend`'s build, `threads` WASM threads, warmed up by the Identity model. */
export async function loadOrt(backend: Backend, threads: number): Promise<OrtModule> {
  const module = backend === 'webgpu' ? await webGpuOrt() : wasmOrt();
  module.env.wasm.numThreads = threads;
  module.env.logLevel = 'error';
  await module.InferenceSession.create(base64ToBytes(IDENTITY_ONNX), { executionProviders: ['wasm'] })
    .then((s) => (performance.mark('inr:runtime-ready'), s.release()))
    // A runtime that cannot start is reported where it matters: when a decoder's session is created.
    .catch(() => undefined);
  return module;
}

function wasmOrt(): OrtModule {
  ort.env.wasm.wasmPaths = { mjs: new URL(wasmMjsUrl, location.href).href, wasm: new URL(wasmUrl, location.href).href };
  return ort as unknown as OrtModule;
}

/**
 * The WebGPU build (its own, larger WASM file), whose sessions ask for WebGPU first and WASM for the rest; errors only
 * in the log (it warns on every session that shape ops run on the CPU, as they should).
 */
async function webGpuOrt(): Promise<OrtModule> {
  const [gpuOrt, mjs, wasm] = await Promise.all([
    import('onnxruntime-web/webgpu'),
    import('onnxruntime-web/ort-wasm-simd-threaded.asyncify.mjs?url'),
    import('onnxruntime-web/ort-wasm-simd-threaded.asyncify.wasm?url'),
  ]);
  gpuOrt.env.wasm.wasmPaths = { mjs: new URL(mjs.default, location.href).href, wasm: new URL(wasm.default, location.href).href };
  const module = gpuOrt as unknown as OrtModule;
  const create = module.InferenceSession.create.bind(module.InferenceSession) as (b: Uint8Array, o?: object) => ReturnType<OrtModule['InferenceSession']['create']>;
  return {
    ...module,
    InferenceSession: { ...module.InferenceSession, create: (bytes: Uint8Array, options?: object) => create(bytes, { logSeverityLevel: 3, ...options, executionProviders: ['webgpu', 'wasm'] }) },
  } as unknown as OrtModule;
}
