/**
 * onnxruntime-web for the page. The runtime's .mjs and .wasm are imported as URLs so Vite fingerprints
 * them and the worker never loads the app bundle (NOTES.md). One thread by default (?threads=N for more).
 *
 * The runtime is started at once, before the model's files arrive: a one-node Identity model is loaded so
 * ORT streams and compiles its 15 MB of WASM while the manifest, ONNX and GMM files are fetched and verified.
 */
import * as ort from 'onnxruntime-web/wasm';
import wasmMjsUrl from 'onnxruntime-web/ort-wasm-simd-threaded.mjs?url';
import wasmUrl from 'onnxruntime-web/ort-wasm-simd-threaded.wasm?url';
import { base64ToBytes } from '../manifest/binary';
import type { OrtModule } from './session';

/** onnx.helper.make_model(Identity x → y, float [1], opset 18, IR 9).SerializeToString(), 68 bytes. */
const IDENTITY_ONNX = 'CAk6OgoQCgF4EgF5IghJZGVudGl0eRIEd2FybVoPCgF4EgoKCAgBEgQKAggBYg8KAXkSCgoICAESBAoCCAFCBAoAEBI=';

let ready: Promise<OrtModule> | null = null;

export function browserOrt(): Promise<OrtModule> {
  if (!ready) {
    ort.env.wasm.wasmPaths = { mjs: new URL(wasmMjsUrl, location.href).href, wasm: new URL(wasmUrl, location.href).href };
    // One thread by default (docs/performance.md compares 1 and 2 per decoder); ?threads=N asks for more where
    // the page is cross-origin isolated (SharedArrayBuffer), e.g. for the benchmark's comparison.
    const asked = Number(new URLSearchParams(location.search).get('threads'));
    ort.env.wasm.numThreads = Number.isInteger(asked) && asked >= 1 && asked <= 8 && globalThis.crossOriginIsolated ? asked : 1;
    ort.env.logLevel = 'error';
    const module = ort as unknown as OrtModule;
    ready = ort.InferenceSession.create(base64ToBytes(IDENTITY_ONNX), { executionProviders: ['wasm'] })
      .then((s) => (performance.mark('inr:runtime-ready'), s.release()))
      // A runtime that cannot start is reported where it matters: when a decoder's session is created.
      .then(() => module, () => module);
  }
  return ready;
}
