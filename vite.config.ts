import { defineConfig } from 'vite';
import type { Plugin } from 'vite';
import directives from './web/content-security-policy.json' with { type: 'json' };

// Cross-origin isolation lets onnxruntime-web use threads where the host allows it; the app runs
// single-threaded without it (any static host), so these headers are an option, not a requirement.
const isolation = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

/**
 * `vite preview` gzips responses on the fly; for the 15 MB ORT runtime and the ONNX decoders that costs more
 * CPU time than the localhost transfer it saves (0.66 s vs 0.10 s measured), so they are sent as they are.
 */
const rawBinaries: Plugin = {
  name: 'inr-raw-binaries',
  configurePreviewServer(server) {
    server.middlewares.use((req, _res, next) => {
      if (/\.(wasm|onnx)(\?|$)/.test(req.url ?? '')) delete req.headers['accept-encoding'];
      next();
    });
  },
};

/**
 * The built page asks for onnxruntime's WASM file from its <head>, so the 15 MB download starts while the app's
 * JavaScript is still loading (ort-browser.ts then gets it from the preload; docs/performance.md, cold load).
 */
const preloadRuntime: Plugin = {
  name: 'inr-preload-runtime',
  apply: 'build',
  transformIndexHtml: {
    order: 'post',
    handler(_html, ctx) {
      const wasm = Object.keys(ctx.bundle ?? {}).find((f) => /ort-wasm-simd-threaded-[^.]+\.wasm$/.test(f));
      return wasm ? [{ tag: 'link', attrs: { rel: 'preload', href: `./${wasm}`, as: 'fetch', type: 'application/wasm', crossorigin: '' }, injectTo: 'head-prepend' }] : [];
    },
  },
};

/**
 * The static site's Content-Security-Policy, defined once in web/content-security-policy.json and served
 * everywhere the built site is: as the build's first <meta> (below), as a header by `vite preview` /
 * `npm start`, and by the e2e static server (tests/e2e/static-server.mjs). What each source is for:
 * - script-src 'self' 'wasm-unsafe-eval': the app's own modules, and compiling onnxruntime's WebAssembly; no
 *   inline script, no eval;
 * - worker-src 'self': the app's own workers, and onnxruntime's threads where the page is cross-origin isolated;
 * - connect-src 'self' https:: the shipped models and hosted model folders (`?model=https://…`);
 * - img-src 'self' data:: the favicon is a data: SVG;
 * - style-src 'self': the built stylesheet (the app sets styles through the CSSOM, which CSP allows);
 * - object-src 'none', base-uri 'self', form-action 'none': nothing the app uses, closed.
 * `vite dev` gets no policy: its hot-reload client injects <style> elements.
 */
export const CONTENT_SECURITY_POLICY: string = Object.entries(directives as Record<string, string[]>)
  .map(([name, sources]) => `${name} ${sources.join(' ')}`)
  .join('; ');

/**
 * The Content-Security-Policy as the built page's first <meta>, so a static host that sends no
 * header still applies it. Build only: `vite dev` injects inline <style> elements.
 */
const securityPolicy: Plugin = {
  name: 'inr-content-security-policy',
  apply: 'build',
  transformIndexHtml: {
    order: 'post',
    handler: () => [{ tag: 'meta', attrs: { 'http-equiv': 'Content-Security-Policy', content: CONTENT_SECURITY_POLICY }, injectTo: 'head-prepend' }],
  },
};

export default defineConfig({
  plugins: [rawBinaries, preloadRuntime, securityPolicy],
  root: 'web',
  publicDir: '../public',
  // Relative asset URLs: the built site works from any folder of any static host.
  base: './',
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1200,
  },
  server: { headers: isolation, host: '127.0.0.1', port: 5173 },
  preview: { headers: { ...isolation, 'Content-Security-Policy': CONTENT_SECURITY_POLICY }, host: '127.0.0.1', port: 4173, strictPort: true },
  optimizeDeps: { exclude: ['onnxruntime-web'] },
});
