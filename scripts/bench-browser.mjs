// Browser benchmark (npm run bench): cold load → first motion, decode time per decoder (60 / 120 frames),
// GMM sample time, JS time per animation frame with 6 compare panels. Medians: the machine is shared.
// Usage: node scripts/bench-browser.mjs [--model NAME] [--runs N] [--json PATH] [--md PATH]   (after `vite build`)
import { existsSync, readFileSync, readdirSync, renameSync, statSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { join } from 'node:path';
import { chromium } from '@playwright/test';
import { preview } from 'vite';

const args = process.argv.slice(2);
const opt = (name, dflt) => (args.includes(`--${name}`) ? args[args.indexOf(`--${name}`) + 1] : dflt);
const MODEL = opt('model', 'default');
const RUNS = Number(opt('runs', '120'));
const COLD_LOADS = 5;
const PORT = 4178;
const JSON_OUT = opt('json', 'docs/performance-browser.json');
const MD = opt('md', 'docs/performance.md');

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};
const quantile = (xs, q) => [...xs].sort((a, b) => a - b)[Math.min(xs.length - 1, Math.floor(q * xs.length))];
const log = (...a) => console.log('[bench]', ...a);

function atomicWrite(path, text) {
  const tmp = `${path}.${process.pid}.tmp`;
  writeFileSync(tmp, text);
  renameSync(tmp, path);
}

function folderBytes(dir) {
  return readdirSync(dir).reduce((n, f) => {
    const p = join(dir, f);
    return n + (statSync(p).isDirectory() ? folderBytes(p) : statSync(p).size);
  }, 0);
}

const manifest = JSON.parse(readFileSync(`public/models/${MODEL}/manifest.json`, 'utf8'));
const server = await preview({ preview: { port: PORT, strictPort: true, open: false }, logLevel: 'warn' });
const base = `http://127.0.0.1:${PORT}/`;
const query = (q = '') => `${base}?${q}${MODEL === 'default' ? '' : `${q ? '&' : ''}model=${MODEL}`}`;
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--disable-gpu', '--disable-quic', '--disable-sync'] });
const results = { date: new Date().toISOString(), model: MODEL, runs: RUNS };

async function openPage(q) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(query(q));
  await page.waitForFunction(() => window.inrMotion?.readyAt, null, { timeout: 120_000 });
  return { page, context, errors };
}

try {
  log(`model ${MODEL}; cold loads ×${COLD_LOADS}`);
  const cold = [];
  for (let i = 0; i < COLD_LOADS; i++) {
    const { page, context } = await openPage('');
    cold.push(await page.evaluate(() => window.inrMotion.readyAt));
    await context.close();
  }
  results.cold_load_to_first_motion_ms = { median: median(cold), all: cold };

  const { page, context, errors } = await openPage('');
  results.environment = {
    cpu: os.cpus()[0]?.model ?? 'unknown',
    cores: os.cpus().length,
    chromium: browser.version(),
    cross_origin_isolated: await page.evaluate(() => crossOriginIsolated),
    webgl_renderer: await page.evaluate(() => {
      const gl = document.createElement('canvas').getContext('webgl2');
      const ext = gl?.getExtension('WEBGL_debug_renderer_info');
      return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : 'unknown';
    }),
  };
  results.decode_ms = {};
  for (const d of manifest.decoders) {
    results.decode_ms[d.id] = {};
    for (const frames of [60, 120]) {
      await page.evaluate(([id, f]) => window.inrMotion.benchDecode(id, f, 20), [d.id, frames]); // warm-up
      const times = await page.evaluate(([id, f, n]) => window.inrMotion.benchDecode(id, f, n), [d.id, frames, RUNS]);
      results.decode_ms[d.id][frames] = { median: median(times), p90: quantile(times, 0.9), runs: times.length };
      log(`${d.id} decode ${frames} frames: median ${median(times).toFixed(2)} ms`);
    }
  }
  results.threads = 1;
  await context.close();

  // The same decode timings with two WASM threads (the page is cross-origin isolated under vite preview).
  const twoThreads = await openPage('threads=2');
  results.decode_ms_2_threads = {};
  for (const d of manifest.decoders) {
    results.decode_ms_2_threads[d.id] = {};
    for (const frames of [60, 120]) {
      await twoThreads.page.evaluate(([id, f]) => window.inrMotion.benchDecode(id, f, 20), [d.id, frames]);
      const times = await twoThreads.page.evaluate(([id, f, n]) => window.inrMotion.benchDecode(id, f, n), [d.id, frames, RUNS]);
      results.decode_ms_2_threads[d.id][frames] = { median: median(times), p90: quantile(times, 0.9), runs: times.length };
      log(`${d.id} decode ${frames} frames, 2 threads: median ${median(times).toFixed(2)} ms`);
    }
  }
  errors.push(...twoThreads.errors);
  const action = manifest.actions[0].name;
  results.sample_us = {};
  for (const d of manifest.decoders) {
    await twoThreads.page.evaluate(([id, a]) => window.inrMotion.benchSample(id, a, 60, 200), [d.id, action]);
    const batches = [];
    for (let i = 0; i < 7; i++) batches.push(await twoThreads.page.evaluate(([id, a]) => window.inrMotion.benchSample(id, a, 60, 500), [d.id, action]));
    const gmmFile = JSON.parse(readFileSync(`public/models/${MODEL}/${d.gmm[action].file}`, 'utf8'));
    results.sample_us[d.id] = { median: median(batches) * 1000, action, length: 60, beta_dim: d.beta_dim, covariance: gmmFile.covariance ?? 'full' };
    log(`${d.id} GMM sample: median ${(median(batches) * 1000).toFixed(1)} µs`);
  }
  await twoThreads.context.close();

  const compare = await openPage('view=compare&preset=seeds&panels=6');
  await compare.page.waitForFunction(() => window.inrMotion.panels.length === 6 && window.inrMotion.panels.every((p) => p.frames > 0), null, { timeout: 120_000 });
  await compare.page.evaluate(() => window.inrMotion.resetFrameTimes());
  await compare.page.waitForTimeout(4000);
  const frames = await compare.page.evaluate(() => window.inrMotion.frameTimes());
  results.frame_js_ms_6_panels = { median: median(frames), p95: quantile(frames, 0.95), frames: frames.length, seconds: 4 };
  log(`6 panels: JS per frame median ${median(frames).toFixed(2)} ms over ${frames.length} frames`);
  errors.push(...compare.errors);
  await compare.context.close();
  results.console_errors = errors;
  results.model_bytes = folderBytes(`public/models/${MODEL}`);
} finally {
  await browser.close();
  await new Promise((r) => server.httpServer.close(r));
}

atomicWrite(JSON_OUT, `${JSON.stringify(results, null, 1)}\n`);
log(`wrote ${JSON_OUT}`);

// The "## Browser" section of docs/performance.md (other sections belong to others and are kept as they are).
const f = (v, d = 2) => v.toFixed(d);
const dec = (id) => manifest.decoders.find((d) => d.id === id)?.label ?? id;
const rows = [
  ['Cold load → first motion on screen (median of 5 fresh contexts)', `${f(results.cold_load_to_first_motion_ms.median / 1000)} s`, '≤ 2.5 s'],
  ...[[results.decode_ms, '1 thread (app default)'], [results.decode_ms_2_threads, '2 threads']].flatMap(([table, threads]) =>
    Object.entries(table).flatMap(([id, byLen]) =>
      Object.entries(byLen).map(([L, r]) => [`${dec(id)} decode, ${L} frames, ${threads} (median of ${r.runs}; p90 ${f(r.p90)} ms)`, `${f(r.median)} ms`, L === '60' ? (id === 'mlp' ? '≤ 3 ms' : '≤ 20 ms') : '—']),
    ),
  ),
  ...Object.entries(results.sample_us).map(([id, r]) => [`GMM sample, one code (${dec(id)}, β ${r.beta_dim}-d, ${r.covariance} covariance)`, `${f(r.median, 1)} µs`, '≤ 50 µs']),
  ['JS time per animation frame, compare view with 6 panels (median; p95)', `${f(results.frame_js_ms_6_panels.median)} ms; ${f(results.frame_js_ms_6_panels.p95)} ms`, '—'],
  ['Shipped model folder', `${f(results.model_bytes / 1e6, 1)} MB`, '≤ 15 MB'],
];
const env = results.environment;
const section = [
  '## Browser',
  '',
  `Measured by \`npm run bench\` (scripts/bench-browser.mjs) on ${results.date.slice(0, 16).replace('T', ' ')} UTC: headless Chromium ${env.chromium}`,
  `(WebGL: ${env.webgl_renderer}), onnxruntime-web WASM (page ${env.cross_origin_isolated ? 'cross-origin isolated' : 'not isolated'}); ${env.cpu}, ${env.cores} cores`,
  'shared with other work, so figures are medians and still noisy. Raw figures: docs/performance-browser.json.',
  `Model: public/models/${MODEL} (exported ${manifest.created ?? '?'}): ${manifest.decoders
    .map((d) => `${d.label} (code ${d.code_dim}-d, decoder.onnx ${f(d.onnx.bytes / 1e6, 1)} MB)`)
    .join(', ')}.`,
  '',
  '| Measure | Result | Target |',
  '| --- | --- | --- |',
  ...rows.map((r) => `| ${r.join(' | ')} |`),
  '',
].join('\n');

let md = existsSync(MD) ? readFileSync(MD, 'utf8') : '# Performance\n\n';
const start = md.search(/^## Browser\s*$/m);
if (start >= 0) {
  const rest = md.slice(start + 1);
  const next = rest.search(/^## /m);
  md = md.slice(0, start) + section + (next >= 0 ? `\n${rest.slice(next)}` : '');
} else {
  md = `${md.trimEnd()}\n\n${section}`;
}
atomicWrite(MD, md.endsWith('\n') ? md : `${md}\n`);
log(`updated the "## Browser" section of ${MD}`);
if (results.console_errors.length) log('console errors seen:', results.console_errors);
