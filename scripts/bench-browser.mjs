// Browser benchmark (npm run bench): cold load → first motion (and a warm reload), decode time per decoder
// (60 / 120 frames) against native baselines measured in the same run on the same machine (PyTorch eager and
// native onnxruntime, 1 thread: python -m inrmotion.export.bench_decode), the decode levers one by
// one, GMM sample time, JS time per animation frame with 6 compare panels. Medians: the machine is shared.
// Usage: node scripts/bench-browser.mjs [--model NAME] [--runs N] [--json PATH] [--md PATH] [--dist DIR]
//        [--baseline-dist DIR --baseline-rev REV]   (after `vite build`; scripts/bench.sh --baseline REV builds REV)
//        [--only figures]   just the 6-panel compare per figure (body / sticks / both, and REV's build when given):
//                           docs/performance-figures.json and the "## Browser: the body" section
//        [--only drag] [--drags N]  just the length-slider drag, N drags per contender (default 2; scripts/bench-drag.mjs;
//                           REV's build too when given):
//                           docs/performance-drag.json and the "## Browser: dragging the length slider" section
import { spawn } from 'node:child_process';
import { createReadStream, existsSync, mkdirSync, readFileSync, readdirSync, renameSync, rmSync, statSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { createServer } from 'node:http';
import { extname, join, normalize, resolve } from 'node:path';
import { createInterface } from 'node:readline';
import { chromium } from '@playwright/test';
import { preview } from 'vite';
import { DRAG_QUERIES, dragBench, dragSection } from './bench-drag.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => (args.includes(`--${name}`) ? args[args.indexOf(`--${name}`) + 1] : dflt);
const MODEL = opt('model', 'default');
const RUNS = Number(opt('runs', '120'));
const COLD_LOADS = 5;
const PORT = 4178;
const JSON_OUT = opt('json', 'docs/performance-browser.json');
const MD = opt('md', 'docs/performance.md');
const PY = 'python/.venv/bin/python';
const DIST = resolve(opt('dist', 'dist')); // the build to serve
const BASELINE_DIST = opt('baseline-dist', null); // an older build: cold loads of both alternate in this run
const BASELINE_REV = opt('baseline-rev', '?');
const ONLY = opt('only', null);
const VARIANTS = `${DIST}/bench`; // graph variants the native bench exports, served by vite preview as bench/…
// The runs the shipped decoders were exported from: committed packed (reports/shipped-runs/, docs/training.md)
const RUN_DIRS = MODEL === 'default'
  ? ['reports/shipped-runs/default-mlp', 'reports/shipped-runs/default-transformer'].filter((r) => existsSync(r))
  : [];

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
const server = await preview({ build: { outDir: DIST }, preview: { port: PORT, strictPort: true, open: false }, logLevel: 'warn' });
const base = `http://127.0.0.1:${PORT}/`;
const query = (q = '') => `${base}?${q}${MODEL === 'default' ? '' : `${q ? '&' : ''}model=${MODEL}`}`;
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--disable-gpu', '--disable-quic', '--disable-sync'] });
const results = { date: new Date().toISOString(), model: MODEL, runs: RUNS, load_average_start: os.loadavg() };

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

const NATIVE_ARGV = ['-m', 'inrmotion.export.bench_decode', '--model', `public/models/${MODEL}`, ...RUN_DIRS.flatMap((r) => ['--run', r])];
const BLOCKS = 6; // browser and native decode timings alternate in this many blocks, so both meet the same load

/**
 * PyTorch eager and native onnxruntime on this machine (1 thread), kept loaded in one Python process that
 * times a block per request (bench_decode --serve); null where the runs are not here.
 */
async function startNative() {
  if (RUN_DIRS.length === 0) return null;
  const argv = [...NATIVE_ARGV, '--variants', VARIANTS, '--serve'];
  log(`native baselines: ${PY} ${argv.join(' ')}`);
  const child = spawn(PY, argv, { stdio: ['pipe', 'pipe', 'inherit'], env: { ...process.env, OMP_NUM_THREADS: '1' } });
  const lines = createInterface({ input: child.stdout })[Symbol.asyncIterator]();
  const next = async () => {
    const { value, done } = await lines.next();
    if (done) throw new Error('the native benchmark (bench_decode --serve) stopped; see its error above');
    return JSON.parse(value);
  };
  const { ready } = await next();
  return {
    ready,
    time: async (decoder, frames, repeats) => {
      child.stdin.write(`${JSON.stringify({ decoder, frames, repeats, warmup: 2 })}\n`);
      return (await next()).times;
    },
    close: () => child.stdin.end(),
  };
}

/**
 * JS time per animation frame of the 6-panel compare view for each figure (and, with --baseline-dist, REV's build,
 * which has no figure option: today's sticks): one page per contender, kept open, measured in interleaved
 * 3-second blocks so every contender meets the same load; medians over all blocks.
 */
async function figureFrames(blocks = 4, seconds = 3) {
  const q = 'view=compare&preset=seeds&panels=6';
  const contenders = [['sticks', `figure=sticks&${q}`], ['body', `figure=body&${q}`], ['both', `figure=both&${q}`]];
  const pages = [];
  let baseServer = null;
  for (const [name, search] of contenders) pages.push([name, await openPage(search)]);
  if (BASELINE_DIST) {
    baseServer = await serveStatic(BASELINE_DIST, PORT + 13);
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`http://127.0.0.1:${PORT + 13}/?${q}${MODEL === 'default' ? '' : `&model=${MODEL}`}`);
    await page.waitForFunction(() => window.inrMotion?.readyAt, null, { timeout: 120_000 });
    pages.push([`baseline ${BASELINE_REV}`, { page, context, errors }]);
  }
  for (const [, { page }] of pages) {
    await page.waitForFunction(() => window.inrMotion.panels.length === 6 && window.inrMotion.panels.every((p) => p.frames > 0), null, { timeout: 120_000 });
  }
  // Only the page being measured plays (Space toggles the shared clock); the others draw nothing meanwhile.
  const setPlaying = async (page, on) => {
    if ((await page.evaluate(() => window.inrMotion.playing)) !== on) await page.keyboard.press('Space');
    await page.waitForFunction((v) => window.inrMotion.playing === v, on);
  };
  for (const [, { page }] of pages) await setPlaying(page, false);
  const times = Object.fromEntries(pages.map(([n]) => [n, []]));
  for (let b = 0; b < blocks; b++) {
    for (const [name, { page }] of pages) {
      await page.bringToFront();
      await setPlaying(page, true);
      await page.evaluate(() => window.inrMotion.resetFrameTimes());
      await page.waitForTimeout(seconds * 1000);
      times[name].push(...(await page.evaluate(() => window.inrMotion.frameTimes())));
      await setPlaying(page, false);
    }
  }
  const out = {};
  for (const [name, { context, errors }] of pages) {
    out[name] = { median: median(times[name]), p95: quantile(times[name], 0.95), frames: times[name].length, seconds: blocks * seconds };
    log(`6 panels, ${name}: JS per frame median ${out[name].median.toFixed(2)} ms (p95 ${out[name].p95.toFixed(2)}) over ${times[name].length} frames`);
    errors.forEach((e) => log(`console error (${name}): ${e}`));
    await context.close();
  }
  if (baseServer) await new Promise((r) => baseServer.close(r));
  return out;
}

/** The "## Browser: the body" section of docs/performance.md from figureFrames' results. */
function figureSection(r, date) {
  const f = (v) => v.toFixed(2);
  const ref = r[`baseline ${BASELINE_REV}`] ?? r.sticks;
  return [
    '## Browser: the body',
    '',
    `Measured by \`${BASELINE_DIST ? `bash scripts/bench.sh --baseline ${BASELINE_REV} --only figures` : 'npm run bench -- --only figures'}\` on ${date.slice(0, 16).replace('T', ' ')} UTC (headless Chromium,`,
    'SwiftShader WebGL, the shared 2-core machine): JS time per animation frame of the compare view with 6 panels',
    '(`view=compare&preset=seeds&panels=6`), one page per contender, interleaved 3-second blocks, medians of every frame.',
    `${BASELINE_DIST ? `"Before" is the build of ${BASELINE_REV} (sticks only, no figure option) in the same run.` : '"Before" is figure=sticks (the drawing path of the build before the body).'}`,
    'Target: the body within 1.5× of before.',
    '',
    '| Contender | JS per frame, median | p95 | frames | vs before |',
    '| --- | --- | --- | --- | --- |',
    ...Object.entries(r).map(([name, x]) => `| ${name} | ${f(x.median)} ms | ${f(x.p95)} ms | ${x.frames} | ${f(x.median / ref.median)}× |`),
    '',
    `Body / before: ${f(r.body.median / ref.median)}× — the 1.5× target is ${r.body.median / ref.median <= 1.5 ? 'met' : 'missed'}. The frame counts are what`,
    'SwiftShader managed in the same 12 s per contender (the CPU rasteriser, not our JavaScript, sets the frame rate there).',
    '',
  ].join('\n');
}

/** Both builds served alike (vite preview's isolation headers, no compression) for the cold-load pair. */
function serveStatic(dir, port) {
  const root = resolve(dir);
  const types = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css', '.json': 'application/json', '.wasm': 'application/wasm' };
  const server = createServer((req, res) => {
    let file = normalize(join(root, decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname)));
    if (!file.startsWith(root)) return void res.writeHead(403).end();
    try {
      if (statSync(file).isDirectory()) file = join(file, 'index.html');
      res.writeHead(200, { 'Content-Type': types[extname(file)] ?? 'application/octet-stream', 'Content-Length': statSync(file).size,
        'Cache-Control': 'no-cache', 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' });
      createReadStream(file).pipe(res);
    } catch {
      res.writeHead(404).end('not found');
    }
  });
  return new Promise((ok) => server.listen(port, '127.0.0.1', () => ok(server)));
}

/** Where a load's time went: the app's performance marks and the big files' resource timings (ms). */
const loadTimeline = (page) =>
  page.evaluate(() => ({
    marks: Object.fromEntries(performance.getEntriesByType('mark').filter((m) => m.name.startsWith('inr:')).map((m) => [m.name.slice(4), m.startTime])),
    files: performance.getEntriesByType('resource').filter((r) => /\.(wasm|onnx|mjs)$|gmm\/|real_samples/.test(r.name)).map((r) => ({
      file: r.name.replace(/^.*?\/\/[^/]+\//, ''), start: r.startTime, end: r.responseEnd, bytes: r.encodedBodySize, transfer: r.transferSize,
    })),
    first_motion: window.inrMotion.readyAt,
  }));

/** Replaces (or appends) the markdown section that starts with `heading` in docs/performance.md. */
function writeSection(heading, section) {
  let md = existsSync(MD) ? readFileSync(MD, 'utf8') : '# Performance\n\n';
  const at = md.search(new RegExp(`^${heading.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}\\s*$`, 'm'));
  if (at >= 0) {
    const rest = md.slice(at + 1);
    const next = rest.search(/^## /m);
    md = md.slice(0, at) + section + (next >= 0 ? `\n${rest.slice(next)}` : '');
  } else {
    md = `${md.trimEnd()}\n\n${section}`;
  }
  atomicWrite(MD, md.endsWith('\n') ? md : `${md}\n`);
}

/** Pages of this build (and of REV's build when given) for the drag: [name, page] at length 40, ready. */
async function dragContenders() {
  const pages = [];
  const open = async (name, url) => {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
    await page.goto(url);
    await page.waitForFunction(() => window.inrMotion?.readyAt && window.inrMotion.panels.length > 0 && window.inrMotion.panels.every((p) => p.frames > 0), null, { timeout: 120_000 });
    pages.push({ name, page, context, errors });
    log(`drag: ${name} ready`);
  };
  let baseServer = null;
  if (BASELINE_DIST) baseServer = await serveStatic(BASELINE_DIST, PORT + 13);
  for (const [view, q] of Object.entries(DRAG_QUERIES)) {
    await open(view, query(q));
    if (baseServer) await open(`${view}, before (${BASELINE_REV})`, `http://127.0.0.1:${PORT + 13}/?${q}${MODEL === 'default' ? '' : `&model=${MODEL}`}`);
  }
  return { pages, close: async () => {
    for (const p of pages) {
      p.errors.forEach((e) => log(`console error (${p.name}): ${e}`));
      await p.context.close();
    }
    if (baseServer) await new Promise((r) => baseServer.close(r));
  } };
}

if (ONLY === 'drag') {
  try {
    const { pages, close } = await dragContenders();
    results.drag_length_slider = await dragBench(pages.map((p) => [p.name, p.page]), { log, drags: Number(opt('drags', '2')) });
    await close();
  } finally {
    await browser.close();
    await new Promise((r) => server.httpServer.close(r));
  }
  results.load_average_end = os.loadavg();
  atomicWrite('docs/performance-drag.json', `${JSON.stringify(results, null, 1)}\n`);
  const command = BASELINE_DIST ? `bash scripts/bench.sh --baseline ${BASELINE_REV} --only drag` : 'npm run bench -- --only drag';
  writeSection('## Browser: dragging the length slider', dragSection(results.drag_length_slider, { date: results.date, command, baselineRev: BASELINE_DIST ? BASELINE_REV : null }));
  log('wrote docs/performance-drag.json and the "## Browser: dragging the length slider" section of docs/performance.md');
  process.exit(0);
}

if (ONLY === 'figures') {
  try {
    results.frame_js_ms_6_panels_by_figure = await figureFrames();
  } finally {
    await browser.close();
    await new Promise((r) => server.httpServer.close(r));
  }
  results.load_average_end = os.loadavg();
  atomicWrite('docs/performance-figures.json', `${JSON.stringify(results, null, 1)}\n`);
  let md = existsSync(MD) ? readFileSync(MD, 'utf8') : '# Performance\n\n';
  const section = figureSection(results.frame_js_ms_6_panels_by_figure, results.date);
  const at = md.search(/^## Browser: the body\s*$/m);
  if (at >= 0) {
    const rest = md.slice(at + 1);
    const next = rest.search(/^## /m);
    md = md.slice(0, at) + section + (next >= 0 ? `\n${rest.slice(next)}` : '');
  } else {
    md = `${md.trimEnd()}\n\n${section}`;
  }
  atomicWrite(MD, md.endsWith('\n') ? md : `${md}\n`);
  log('wrote docs/performance-figures.json and the "## Browser: the body" section of docs/performance.md');
  process.exit(0);
}

mkdirSync(VARIANTS, { recursive: true });
let native = null;
try {
  native = await startNative();
  log(`model ${MODEL}; cold loads ×${COLD_LOADS}`);
  const cold = [];
  const timelines = [];
  for (let i = 0; i < COLD_LOADS; i++) {
    const { page, context } = await openPage('');
    cold.push(await page.evaluate(() => window.inrMotion.readyAt));
    timelines.push(await loadTimeline(page));
    await context.close();
  }
  results.cold_load_to_first_motion_ms = { median: median(cold), all: cold };
  results.cold_load_timelines = timelines;
  // A repeat visit: the same browser profile reloads the page (HTTP cache, and V8's cache of the WASM module
  // compiled by streaming compilation).
  const warm = [];
  const warmTimelines = [];
  {
    const { page, context } = await openPage('');
    for (let i = 0; i < COLD_LOADS; i++) {
      await page.reload();
      await page.waitForFunction(() => window.inrMotion?.readyAt, null, { timeout: 120_000 });
      warm.push(await page.evaluate(() => window.inrMotion.readyAt));
      warmTimelines.push(await loadTimeline(page));
    }
    await context.close();
  }
  results.warm_reload_to_first_motion_ms = { median: median(warm), all: warm };
  if (BASELINE_DIST) {
    // The same-run baseline: fresh contexts alternate between this build and REV's, served by one plain server each.
    const servers = [await serveStatic(DIST, PORT + 11), await serveStatic(BASELINE_DIST, PORT + 12)];
    const pair = { current: [], baseline: [] };
    for (let i = 0; i < COLD_LOADS; i++) {
      for (const [key, port] of [['current', PORT + 11], ['baseline', PORT + 12]]) {
        const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
        const page = await context.newPage();
        await page.goto(`http://127.0.0.1:${port}/${MODEL === 'default' ? '' : `?model=${MODEL}`}`);
        await page.waitForFunction(() => window.inrMotion?.readyAt, null, { timeout: 120_000 });
        pair[key].push(await page.evaluate(() => window.inrMotion.readyAt));
        await context.close();
      }
    }
    await Promise.all(servers.map((x) => new Promise((r) => x.close(r))));
    results.cold_load_vs_baseline_ms = { baseline_rev: BASELINE_REV, current: { median: median(pair.current), all: pair.current }, baseline: { median: median(pair.baseline), all: pair.baseline } };
    log(`cold load, alternating: this build ${median(pair.current).toFixed(0)} ms, ${BASELINE_REV} ${median(pair.baseline).toFixed(0)} ms`);
  }
  results.warm_reload_timelines = warmTimelines;
  log(`cold load median ${median(cold).toFixed(0)} ms; warm reload median ${median(warm).toFixed(0)} ms`);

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
  results.native_decode_ms = {};
  const per = Math.ceil(RUNS / BLOCKS);
  for (const d of manifest.decoders) {
    results.decode_ms[d.id] = {};
    for (const frames of [60, 120]) {
      await page.evaluate(([id, f]) => window.inrMotion.benchDecode(id, f, 20), [d.id, frames]); // warm-up
      const times = [];
      const nativeTimes = {};
      for (let b = 0; b < BLOCKS; b++) {
        times.push(...(await page.evaluate(([id, f, n]) => window.inrMotion.benchDecode(id, f, n), [d.id, frames, per])));
        // Native baselines for the INR decoders (bench_decode loads INR runs); ACTOR gets its browser figure only
        const block = native && !d.prior ? await native.time(d.id, frames, per) : {};
        for (const [k, v] of Object.entries(block)) (nativeTimes[k] ??= []).push(...v);
      }
      results.decode_ms[d.id][frames] = { median: median(times), p90: quantile(times, 0.9), min: Math.min(...times), runs: times.length };
      if (native && !d.prior) {
        (results.native_decode_ms[d.id] ??= {})[frames] = Object.fromEntries(Object.entries(nativeTimes).map(([k, v]) => [k, { median: median(v), p90: quantile(v, 0.9), min: Math.min(...v), runs: v.length }]));
      }
      log(`${d.id} decode ${frames} frames: browser median ${median(times).toFixed(2)} ms` + Object.entries(nativeTimes).map(([k, v]) => `, ${k} ${median(v).toFixed(2)} ms`).join(''));
    }
  }
  results.threads = 1;

  // The decode levers, each against the shipped graph with the app's options, round-robin in one page.
  const mlp = manifest.decoders.find((d) => d.id === 'mlp');
  const shippedUrl = (d) => `${base}models/${MODEL}/${d.onnx.file}`;
  const lever = async (d, frames, contenders) => {
    const { times, createMs } = await page.evaluate(([c, cd, od, f, n]) => window.inrMotionBench.compare(c, cd, od, f, n), [contenders, d.code_dim, d.output_dim, frames, RUNS]);
    return Object.fromEntries(Object.entries(times).map(([k, v]) => [k, { median: median(v), p90: quantile(v, 0.9), min: Math.min(...v), runs: v.length, create_ms: createMs[k], ...contenders.find((c) => c.name === k) }]));
  };
  const app = { executionProviders: ['wasm'], graphOptimizationLevel: 'all' };
  results.levers = {};
  if (mlp) {
    const plain = existsSync(`${VARIANTS}/mlp-no-tau-table.onnx`) ? [{ name: 'no_tau_table', url: `${base}bench/mlp-no-tau-table.onnx`, options: app }] : [];
    for (const frames of [60, 120]) {
      results.levers[`mlp_${frames}`] = await lever(mlp, frames, [{ name: 'shipped', url: shippedUrl(mlp), options: app }, ...plain,
        ...(frames === 60 ? [
          { name: 'opt_basic', url: shippedUrl(mlp), options: { ...app, graphOptimizationLevel: 'basic' } },
          { name: 'opt_disabled', url: shippedUrl(mlp), options: { ...app, graphOptimizationLevel: 'disabled' } },
          { name: 'no_mem_pattern', url: shippedUrl(mlp), options: { ...app, enableMemPattern: false } },
          { name: 'batch_fixed_1', url: shippedUrl(mlp), options: { ...app, freeDimensionOverrides: { batch: 1 } } },
          { name: 'parallel_mode', url: shippedUrl(mlp), options: { ...app, executionMode: 'parallel' } },
        ] : [])]);
      log(`levers mlp ${frames}: ${Object.entries(results.levers[`mlp_${frames}`]).map(([k, v]) => `${k} ${v.median.toFixed(2)}`).join(', ')} ms`);
    }
  }
  const transformer = manifest.decoders.find((d) => d.id === 'transformer');
  if (transformer) {
    results.levers.transformer_60 = await lever(transformer, 60, [{ name: 'shipped', url: shippedUrl(transformer), options: app },
      { name: 'batch_fixed_1', url: shippedUrl(transformer), options: { ...app, freeDimensionOverrides: { batch: 1 } } },
      { name: 'no_mem_pattern', url: shippedUrl(transformer), options: { ...app, enableMemPattern: false } },
      { name: 'opt_basic', url: shippedUrl(transformer), options: { ...app, graphOptimizationLevel: 'basic' } }]);
    log(`levers transformer 60: ${Object.entries(results.levers.transformer_60).map(([k, v]) => `${k} ${v.median.toFixed(2)}`).join(', ')} ms`);
  }
  // One run for the 6 panels of compare/gallery against six runs of one code.
  results.batch_6_panels = {};
  for (const d of manifest.decoders) {
    const r = await lever(d, 60, [{ name: 'one', url: shippedUrl(d), options: app }, { name: 'six_in_one_run', url: shippedUrl(d), options: app, batch: 6 }]);
    results.batch_6_panels[d.id] = { six_runs_ms: 6 * r.one.median, one_run_of_six_ms: r.six_in_one_run.median };
    log(`${d.id}: 6 panels as 6 runs ${(6 * r.one.median).toFixed(2)} ms, as one run ${r.six_in_one_run.median.toFixed(2)} ms`);
  }
  // JS after the decoder: 6D → rotation matrices and FK over the whole motion.
  results.postprocess_ms = {};
  for (const frames of [60, 120]) {
    const d = mlp ?? manifest.decoders[0];
    const v = await page.evaluate(([u, cd, od, f, n]) => window.inrMotionBench.postprocess(u, cd, od, f, n), [shippedUrl(d), d.code_dim, d.output_dim, frames, RUNS]);
    results.postprocess_ms[frames] = { median: median(v), p90: quantile(v, 0.9), runs: v.length };
    log(`6D + FK, ${frames} frames: ${median(v).toFixed(3)} ms`);
  }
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
  for (const d of manifest.decoders.filter((x) => !x.prior)) { // GMM sampling; ACTOR draws z ~ N(0, I)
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
  {
    const { pages, close } = await dragContenders();
    results.drag_length_slider = await dragBench(pages.map((p) => [p.name, p.page]), { log, drags: Number(opt('drags', '2')) });
    await close();
  }
  results.console_errors = errors;
  results.model_bytes = folderBytes(`public/models/${MODEL}`);
} finally {
  native?.close();
  await browser.close();
  await new Promise((r) => server.httpServer.close(r));
}

// Ratios from the interleaved blocks: medians (and, less sensitive to a neighbour's bursts, the best runs).
results.native = native && { ...native.ready, command: `${PY} ${NATIVE_ARGV.join(' ')} --serve`, blocks: BLOCKS };
results.ratios = {};
if (native) {
  for (const d of manifest.decoders.filter((x) => !x.prior)) {
    results.ratios[d.id] = {};
    for (const frames of ['60', '120']) {
      const b = results.decode_ms[d.id][frames];
      const n = results.native_decode_ms[d.id][frames];
      results.ratios[d.id][frames] = { browser_ms: b.median, torch_eager_ms: n.torch_eager.median, ort_native_ms: n.ort_native_shipped.median,
        browser_over_torch_eager: b.median / n.torch_eager.median, browser_over_ort_native: b.median / n.ort_native_shipped.median,
        best_browser_over_torch_eager: b.min / n.torch_eager.min, best_browser_over_ort_native: b.min / n.ort_native_shipped.min };
    }
    log(`${d.id} 60 frames: browser / PyTorch eager ${results.ratios[d.id]['60'].browser_over_torch_eager.toFixed(2)}, browser / native ORT ${results.ratios[d.id]['60'].browser_over_ort_native.toFixed(2)}`);
  }
}
rmSync(VARIANTS, { recursive: true, force: true });
results.load_average_end = os.loadavg();

atomicWrite(JSON_OUT, `${JSON.stringify(results, null, 1)}\n`);
log(`wrote ${JSON_OUT}`);

// The "## Browser" section of docs/performance.md (other sections belong to others and are kept as they are).
const f = (v, d = 2) => v.toFixed(d);
const dec = (id) => manifest.decoders.find((d) => d.id === id)?.label ?? id;
const rows = [
  ['Cold load → first motion on screen (median of 5 fresh contexts)', `${f(results.cold_load_to_first_motion_ms.median / 1000)} s (${results.cold_load_to_first_motion_ms.all.map((x) => f(x / 1000)).join(', ')})`, '≤ 2.5 s'],
  ['Warm reload → first motion (same profile, median of 5)', `${f(results.warm_reload_to_first_motion_ms.median / 1000)} s`, '—'],
  ...(results.cold_load_vs_baseline_ms ? [[`Cold load, 5 fresh contexts alternating with the build of ${results.cold_load_vs_baseline_ms.baseline_rev} (same server, same run): this build / baseline`, `${f(results.cold_load_vs_baseline_ms.current.median / 1000)} s / ${f(results.cold_load_vs_baseline_ms.baseline.median / 1000)} s`, '≤ 2.5 s']] : []),
  ...[[results.decode_ms, '1 thread (app default)'], [results.decode_ms_2_threads, '2 threads']].flatMap(([table, threads]) =>
    Object.entries(table).flatMap(([id, byLen]) =>
      Object.entries(byLen).map(([L, r]) => [`${dec(id)} decode, ${L} frames, ${threads} (median of ${r.runs}; p90 ${f(r.p90)} ms)`, `${f(r.median)} ms`, '—']),
    ),
  ),
  ...Object.entries(results.sample_us).map(([id, r]) => [`GMM sample, one code (${dec(id)}, β ${r.beta_dim}-d, ${r.covariance} covariance)`, `${f(r.median, 1)} µs`, '≤ 50 µs']),
  ['JS time per animation frame, compare view with 6 panels, default figure (the body; median; p95)', `${f(results.frame_js_ms_6_panels.median)} ms; ${f(results.frame_js_ms_6_panels.p95)} ms`, '—'],
  ...Object.entries(results.drag_length_slider ?? {}).map(([name, r]) => [`Dragging the length slider, ${name.replace('compare6', 'compare view with 6 panels').replace(/^single/, 'single view')}: input → on screen p50; p95 (frames > 33 ms; main-thread stalls > 33 ms; "Browser: dragging the length slider")`,
    `${f(r.latency_p50_ms, 0)} ms; ${f(r.latency_p95_ms, 0)} ms (${r.frames_over_33ms} / ${r.frames}; ${r.stalls_over_33ms})`, name.startsWith('compare6') ? 'p95 ≤ 50 ms' : '—']),
  ['Shipped model folder', `${f(results.model_bytes / 1e6, 1)} MB`, '≤ 15 MB'],
];
const target = (id) => (id === 'mlp' ? ['browser / PyTorch eager', 1.0] : ['browser / native ORT', 1.5]);
const ratioRows = Object.entries(results.ratios).flatMap(([id, byLen]) =>
  Object.entries(byLen).map(([L, r]) => {
    const [what, limit] = target(id);
    const value = id === 'mlp' ? r.browser_over_torch_eager : r.browser_over_ort_native;
    const best = id === 'mlp' ? r.best_browser_over_torch_eager : r.best_browser_over_ort_native;
    return [`${dec(id)}, ${L} frames`, `${f(r.browser_ms)} ms`, `${f(r.torch_eager_ms)} ms`, `${f(r.ort_native_ms)} ms`,
      `**${f(r.browser_over_torch_eager)}** (best runs ${f(r.best_browser_over_torch_eager)})`, `**${f(r.browser_over_ort_native)}** (best runs ${f(r.best_browser_over_ort_native)})`,
      L === '60' ? `${what} ≤ ${f(limit, 1)}: ${value <= limit ? 'met' : 'missed'} (best runs: ${best <= limit ? 'met' : 'missed'})` : '—'];
  }));
const LEVER_LABELS = {
  shipped: 'shipped graph, app options (WASM, graph optimisation "all")',
  shipped_mlp: 'shipped graph (with its τ table), app options (WASM, graph optimisation "all")',
  no_tau_table: 'same weights without the τ table (the per-frame W_τ·τ(t) product)',
  opt_basic: 'graphOptimizationLevel "basic"', opt_disabled: 'graphOptimizationLevel "disabled" (τ table not folded)',
  no_mem_pattern: 'enableMemPattern false', batch_fixed_1: 'freeDimensionOverrides { batch: 1 }', parallel_mode: 'executionMode "parallel"',
};
const leverRows = Object.entries(results.levers).flatMap(([key, byName]) =>
  Object.entries(byName).map(([name, r]) => [`${key.replace('mlp_', 'MLP, ').replace('transformer_', 'Transformer, ')} frames: ${LEVER_LABELS[name === 'shipped' && key.startsWith('mlp') ? 'shipped_mlp' : name] ?? name}`, `${f(r.median)} ms (best ${f(r.min)} ms; session ${f(r.create_ms, 0)} ms)`, `${f(r.median / byName.shipped.median)}× (best ${f(r.min / byName.shipped.min)}×)`]));
const batchRows = Object.entries(results.batch_6_panels).map(([id, r]) => [`${dec(id)}: 6 panels × 60 frames as one batch of 6 (vs 6 runs)`, `${f(r.one_run_of_six_ms)} ms (vs ${f(r.six_runs_ms)} ms)`, `${f(r.one_run_of_six_ms / r.six_runs_ms)}×`]);
const postRows = Object.entries(results.postprocess_ms).map(([L, r]) => [`JS 6D → matrix + FK after the decoder, ${L} frames`, `${f(r.median, 3)} ms`, '—']);
// Where a cold load's time goes: median over the fresh contexts of each mark / file time.
const tl = results.cold_load_timelines;
const medOf = (fn) => median(tl.map(fn).filter((x) => Number.isFinite(x)));
const fileTime = (t, re, key) => t.files.find((x) => re.test(x.file))?.[key];
const firstDecoder = manifest.decoders.find((d) => tl[0]?.marks[`session-${d.id}`] !== undefined)?.id ?? 'mlp';
const onnxFetched = [...new Set(tl.flatMap((t) => t.files.filter((x) => x.file.endsWith('.onnx')).map((x) => x.file)))];
const coldRows = [
  ['ORT WASM file fetched (start → end)', `${f(medOf((t) => fileTime(t, /\.wasm$/, 'start')), 0)} → ${f(medOf((t) => fileTime(t, /\.wasm$/, 'end')), 0)} ms`],
  ['runtime ready (WASM compiled, first session)', `${f(medOf((t) => t.marks['runtime-ready']), 0)} ms`],
  ['manifest + skeleton verified (model opened)', `${f(medOf((t) => t.marks['model-opened']), 0)} ms`],
  [`${firstDecoder}/decoder.onnx fetched (start → end)`, `${f(medOf((t) => fileTime(t, new RegExp(`${firstDecoder}/decoder\\.onnx$`), 'start')), 0)} → ${f(medOf((t) => fileTime(t, new RegExp(`${firstDecoder}/decoder\\.onnx$`), 'end')), 0)} ms`],
  [`${firstDecoder} session created and warmed up`, `${f(medOf((t) => t.marks[`session-${firstDecoder}`]), 0)} ms`],
  ['first frame with a motion drawn', `${f(medOf((t) => t.marks['first-frame']), 0)} ms`],
];
const env = results.environment;
const nat = results.native;
const section = [
  '## Browser',
  '',
  `Measured by \`npm run bench\` (scripts/bench-browser.mjs) on ${results.date.slice(0, 16).replace('T', ' ')} UTC: headless Chromium ${env.chromium}`,
  `(WebGL: ${env.webgl_renderer}), onnxruntime-web WASM (page ${env.cross_origin_isolated ? 'cross-origin isolated' : 'not isolated'}); ${env.cpu}, ${env.cores} cores`,
  `shared with other work (load average ${f(results.load_average_start[0], 1)} at the start, ${f(results.load_average_end[0], 1)} at the end), so figures are medians and still noisy. Raw figures: docs/performance-browser.json.`,
  `Model: public/models/${MODEL} (exported ${manifest.created ?? '?'}): ${manifest.decoders
    .map((d) => `${d.label} (code ${d.code_dim}-d, decoder.onnx ${f(d.onnx.bytes / 1e6, 1)} MB)`)
    .join(', ')}.`,
  '',
  '| Measure | Result | Target |',
  '| --- | --- | --- |',
  ...rows.map((r) => `| ${r.join(' | ')} |`),
  '',
  '### Browser against native, same run, same machine',
  '',
  ...(nat
    ? [`Native baselines: \`${nat.command}\` — PyTorch ${nat.torch} eager through inrmotion.model.decoders (the run's`,
      'weights) and native onnxruntime on the same decoder.onnx the browser loads, 1 thread each. The browser figure is the app path of the',
      `table above (1 thread); browser and native timings alternate in ${nat.blocks} blocks of ${Math.ceil(RUNS / nat.blocks)} runs each, so both meet the same load. Medians;`,
      '"best runs" is the ratio of the fastest runs, which a neighbour\'s bursts disturb least.',
      '',
      '| Decoder, frames | Browser | PyTorch eager | native onnxruntime | browser / PyTorch | browser / native ORT | Target |',
      '| --- | --- | --- | --- | --- | --- | --- |',
      ...ratioRows.map((r) => `| ${r.join(' | ')} |`)]
    : ['No native baseline: the packed runs the model was exported from (reports/shipped-runs/default-*) are not here.']),
  '',
  `### Decode levers (one page, round-robin, ${RUNS} runs each after 10 warm-up rounds, medians)`,
  '',
  '| Lever | Time: median (best run; session creation + warm-up) | vs shipped |',
  '| --- | --- | --- |',
  ...[...leverRows, ...batchRows, ...postRows].map((r) => `| ${r.join(' | ')} |`),
  '',
  '### Cold load: where the time goes (ms after navigation start, median of the fresh contexts)',
  '',
  '| Step | When |',
  '| --- | --- |',
  ...coldRows.map((r) => `| ${r.join(' | ')} |`),
  '',
  `ONNX files fetched by a cold load of the single view: ${onnxFetched.join(', ') || 'none'}. Warm reload (same profile) median ${f(results.warm_reload_to_first_motion_ms.median, 0)} ms;`,
  `its runtime is ready at ${f(median(results.warm_reload_timelines.map((t) => t.marks['runtime-ready'])), 0)} ms (cold: ${f(medOf((t) => t.marks['runtime-ready']), 0)} ms).`,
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
