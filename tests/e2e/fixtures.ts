// Shared by the e2e specs: a page that records console errors and page errors (every test asserts there are
// none, except the resource failures it provoked on purpose), and helpers that read real pixels.
import { expect, test as base } from '@playwright/test';
import type { Page } from '@playwright/test';

/** INR_E2E_MODEL=NAME runs the suite against public/models/NAME instead of the default model. */
const MODEL = process.env['INR_E2E_MODEL'];

export function appUrl(query = ''): string {
  const q = new URLSearchParams(query.replace(/^\?/, ''));
  if (MODEL) q.set('model', MODEL);
  const s = q.toString();
  return s ? `./?${s}` : './';
}

export const modelPath = (rel: string) => `**/models/${MODEL ?? 'default'}/${rel}`;

interface Console {
  errors: string[];
  /** Substrings of console errors this test provokes on purpose (e.g. a 404 it routed). */
  allow: (fragment: string) => void;
}

export const test = base.extend<{ consoleLog: Console }>({
  consoleLog: [
    async ({ page }, use) => {
      const errors: string[] = [];
      const allowed: string[] = [];
      page.on('console', (m) => {
        if (m.type() === 'error') errors.push(`console.error: ${m.text()} @ ${m.location().url}`);
      });
      page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
      await use({ errors, allow: (f) => allowed.push(f) });
      const unexpected = errors.filter((e) => !allowed.some((f) => e.includes(f)));
      expect(unexpected, 'console errors / uncaught exceptions').toEqual([]);
    },
    { auto: true },
  ],
});
export { expect };

export interface ProbePanel { title: string; details: string; kind: string; frames: number; fps: number; firstFrame: number[] }

export async function waitReady(page: Page, generations = 1): Promise<void> {
  await page.waitForFunction((n) => (window.inrMotion?.ready ?? false) && (window.inrMotion?.generations ?? 0) >= n, generations, { timeout: 30_000 });
}

/** Waits until a new generation round completes after `action`. */
export async function afterRegeneration(page: Page, action: () => Promise<unknown>): Promise<void> {
  const before = await page.evaluate(() => window.inrMotion!.generations);
  await action();
  await page.waitForFunction((n) => window.inrMotion!.generations > n, before, { timeout: 30_000 });
}

/**
 * Waits until the app's animation loop has completed `n` more frames, counted by the probe's frame record
 * (resetFrameTimes / frameTimes), so whatever changed before this call is on the canvas. No wall-clock sleep.
 */
export async function framesDrawn(page: Page, n = 2): Promise<void> {
  await page.evaluate(() => window.inrMotion!.resetFrameTimes());
  await page.waitForFunction((k) => window.inrMotion!.frameTimes().length >= k, n, { timeout: 10_000 });
}

export const panels = (page: Page) => page.evaluate(() => window.inrMotion!.panels) as Promise<ProbePanel[]>;
export const manifestOf = (page: Page) =>
  page.evaluate(async (url) => (await fetch(url)).json(), `models/${MODEL ?? 'default'}/manifest.json`) as Promise<{
    actions: { name: string; label: string; min_length: number; max_length: number }[];
    decoders: { id: string; label: string; onnx: { file: string }; gmm: Record<string, { file: string }> }[];
  }>;

/**
 * RGBA pixels of a CSS-pixel rectangle of the WebGL canvas (the drawing buffer is preserved), as a compact
 * summary: the number of pixels that differ from the background and a per-pixel copy for comparisons.
 */
export async function canvasPixels(page: Page, rect?: { x: number; y: number; w: number; h: number }): Promise<{ ink: number; data: number[] }> {
  return page.evaluate((r) => {
    const c = document.getElementById('canvas') as HTMLCanvasElement;
    const scale = c.width / c.clientWidth;
    const { x, y, w, h } = r ?? { x: 0, y: 0, w: c.clientWidth, h: c.clientHeight };
    const W = Math.max(1, Math.round(w / 4));
    const H = Math.max(1, Math.round(h / 4));
    const out = document.createElement('canvas');
    out.width = W;
    out.height = H;
    const ctx = out.getContext('2d')!;
    ctx.drawImage(c, x * scale, y * scale, w * scale, h * scale, 0, 0, W, H);
    const px = ctx.getImageData(0, 0, W, H).data;
    let ink = 0;
    for (let i = 0; i < px.length; i += 4) {
      // Figures are saturated (blue / orange) or dark; the ground and background are light greys.
      const mx = Math.max(px[i]!, px[i + 1]!, px[i + 2]!), mn = Math.min(px[i]!, px[i + 1]!, px[i + 2]!);
      if (mx - mn > 60 || mx < 120) ink++;
    }
    return { ink, data: Array.from(px) };
  }, rect);
}

export function pixelDiff(a: number[], b: number[]): number {
  let n = 0;
  for (let i = 0; i < a.length; i += 4) if (Math.abs(a[i]! - b[i]!) + Math.abs(a[i + 1]! - b[i + 1]!) + Math.abs(a[i + 2]! - b[i + 2]!) > 30) n++;
  return n;
}

/** Panel rectangles in canvas CSS pixels. */
export function panelRects(page: Page): Promise<{ x: number; y: number; w: number; h: number }[]> {
  return page.evaluate(() => {
    const c = document.getElementById('canvas')!.getBoundingClientRect();
    return [...document.querySelectorAll('.panel')].map((p) => {
      const r = p.getBoundingClientRect();
      return { x: r.left - c.left, y: r.top - c.top, w: r.width, h: r.height };
    });
  });
}
