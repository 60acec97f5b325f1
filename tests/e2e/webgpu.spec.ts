// ?backend=webgpu on a real WebGPU adapter: headless Chromium exposes one on SwiftShader's Vulkan with the flags
// below (NOTES.md, "WebGPU in headless Chromium"). Every shipped decoder's WebGPU output must match the WASM
// build's — joints within 1 mm — for several actions, lengths and seeds. Without an adapter the spec fails and says
// so: the parity is then unchecked, which must not read as a pass. (SwiftShader's timings say nothing about a GPU.)
import type { Browser, Page } from '@playwright/test';
import { chromium } from '@playwright/test';
import { appUrl, expect, test } from './fixtures';

const WEBGPU_FLAGS = ['--enable-unsafe-webgpu', '--use-webgpu-adapter=swiftshader', '--enable-features=Vulkan'];
const CASES = [
  { action: 'walk', length: 60, seed: 0 },
  { action: 'jump', length: 45, seed: 3 },
  { action: 'cartwheel', length: 90, seed: 7 },
  { action: 'punch', length: 123, seed: 11 },
];

let browser: Browser;
test.beforeAll(async () => {
  // A browser of its own: the suite's --disable-gpu would take the adapter away.
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--disable-quic', '--disable-sync', ...WEBGPU_FLAGS] });
});
test.afterAll(async () => browser?.close());

async function open(baseURL: string, query: string): Promise<{ page: Page; errors: string[]; files: string[] }> {
  const context = await browser.newContext({ baseURL, viewport: { width: 900, height: 600 } });
  const files: string[] = []; // what the page and its decoder worker fetched
  context.on('request', (r) => files.push(new URL(r.url()).pathname));
  const page = await context.newPage();
  const errors: string[] = [];
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(appUrl(query));
  // SwiftShader compiles WebGPU shaders on the CPU: a first motion may take longer than the suite's 30 s here
  await page.waitForFunction(() => window.inrMotion?.ready ?? false, null, { timeout: 120_000 });
  return { page, errors, files };
}

test('every decoder decodes with WebGPU within 1 mm of WASM', async ({ baseURL }) => {
  test.setTimeout(400_000);
  const gpu = await open(baseURL!, 'backend=webgpu');
  const adapter = await gpu.page.evaluate(async () => {
    const g = (navigator as Navigator & { gpu?: { requestAdapter(): Promise<{ info?: { vendor?: string; architecture?: string } } | null> } }).gpu;
    const a = g ? await g.requestAdapter().catch(() => null) : null;
    return a ? `${a.info?.vendor ?? '?'} / ${a.info?.architecture ?? '?'}` : null;
  });
  expect(adapter, `no WebGPU adapter in this Chromium with ${WEBGPU_FLAGS.join(' ')}: the WebGPU/WASM parity is NOT checked here`).not.toBeNull();
  await expect(gpu.page.locator('body')).toHaveAttribute('data-backend', 'webgpu');
  await expect(gpu.page.locator('.notice-text').filter({ hasText: /WebGPU/ })).toHaveCount(0);
  const wasm = await open(baseURL!, '');
  await expect(wasm.page.locator('body')).toHaveAttribute('data-backend', 'wasm');
  // the decoders really run on onnxruntime-web's WebGPU build (its own WASM file), and only on that page
  const asyncify = (files: string[]) => files.some((f) => /ort-wasm-simd-threaded\.asyncify[^/]*\.wasm$/.test(f));
  expect(asyncify(gpu.files), 'the WebGPU page loads the WebGPU build').toBe(true);
  expect(asyncify(wasm.files), 'the WASM page does not').toBe(false);

  const decoders = await wasm.page.evaluate(() => [...document.querySelectorAll<HTMLInputElement>('input[name=decoder]')].map((i) => i.value));
  expect(decoders.length).toBeGreaterThan(0);
  const worst: Record<string, number> = {};
  for (const decoder of decoders) {
    for (const c of CASES) {
      const req = { decoder, ...c };
      const [a, b] = await Promise.all([gpu, wasm].map(({ page }) => page.evaluate((r) => window.inrMotion!.decodedJoints(r), req)));
      expect(a!.length, `${decoder} ${c.action} ${c.length}`).toBe(b!.length);
      expect(a!.length).toBeGreaterThan(0);
      let d = 0;
      for (let i = 0; i < a!.length; i += 3) d = Math.max(d, Math.hypot(a![i]! - b![i]!, a![i + 1]! - b![i + 1]!, a![i + 2]! - b![i + 2]!));
      worst[`${decoder} ${c.action} ${c.length}`] = d;
    }
  }
  console.log(`WebGPU (${adapter}) vs WASM, largest joint distance per case (m): ${JSON.stringify(worst)}`);
  for (const [k, d] of Object.entries(worst)) expect(d, k).toBeLessThan(1e-3);
  expect([...gpu.errors, ...wasm.errors]).toEqual([]);
});
